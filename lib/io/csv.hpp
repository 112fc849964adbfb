#pragma once
// CSV files of results. Numbers are written in the shortest form that reads
// back to the same double, so equal runs give byte-identical files.
#include <cstdio>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sprat {

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Creates an output folder and its parents; IoError naming the folder and
// the reason (a path through a file, a read-only file system, …).
void create_folder(const std::string& dir);

class CsvFile {
 public:
  CsvFile() = default;
  CsvFile(const std::string& path, std::initializer_list<const char*> columns);
  CsvFile(const std::string& path, std::span<const char* const> columns);
  // Continues a file written by an earlier run (a resume): checks its header,
  // cuts it back to `bytes` (where a checkpoint recorded its end) and appends.
  // IoError if the file is missing, has other columns or is shorter.
  static CsvFile resume(const std::string& path, std::span<const char* const> columns, std::uint64_t bytes);
  ~CsvFile();
  CsvFile(CsvFile&& o) noexcept;
  CsvFile& operator=(CsvFile&& o) noexcept;
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;

  void row(std::initializer_list<double> values);
  // A row whose first column is text (written as is: no commas or quotes).
  void row(std::string_view label, std::initializer_list<double> values);
  void row(std::span<const double> values);
  void row(std::string_view label, std::span<const double> values);
  // Throw IoError naming the file when the disk refuses. After a failure the
  // file is cut back to its end at the last successful flush, so it never
  // ends in half a row.
  void flush();
  void sync();  // flush, then fsync: the rows are on disk
  std::uint64_t bytes() const { return good_bytes_; }  // size at the last successful flush
  const std::string& path() const { return path_; }

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::size_t columns_ = 0;
  std::string line_;
  std::uint64_t good_bytes_ = 0;
  [[noreturn]] void fail(const char* what);
};

}  // namespace sprat
