#include "io/csv.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

namespace sprat {

namespace {
std::string header_line(std::span<const char* const> columns) {
  std::string header;
  for (const char* c : columns) {
    if (!header.empty()) header += ',';
    header += c;
  }
  return header + '\n';
}
}  // namespace

void create_folder(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(dir + ": cannot create the output folder: " + ec.message());
}

CsvFile::CsvFile(const std::string& path, std::initializer_list<const char*> columns)
    : CsvFile(path, std::span<const char* const>(columns.begin(), columns.size())) {}

CsvFile::CsvFile(const std::string& path, std::span<const char* const> columns)
    : file_(std::fopen(path.c_str(), "w")), path_(path), columns_(columns.size()) {
  if (!file_) throw IoError(path + ": cannot write: " + std::strerror(errno));
  std::fputs(header_line(columns).c_str(), file_);
}

CsvFile CsvFile::resume(const std::string& path, std::span<const char* const> columns, std::uint64_t bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) throw IoError(path + ": cannot resume: " + ec.message());
  if (size < bytes)
    throw IoError(fmt::format("{}: cannot resume: {} bytes, shorter than the {} the checkpoint recorded (the file "
                              "was cut or replaced since)",
                              path, size, bytes));
  const std::string header = header_line(columns);
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  if (first + '\n' != header)
    throw IoError(fmt::format("{}: cannot resume: its header is not `{}`", path, header.substr(0, header.size() - 1)));
  in.close();
  fs::resize_file(path, bytes, ec);
  if (ec) throw IoError(path + ": cannot resume: " + ec.message());
  CsvFile f;
  f.file_ = std::fopen(path.c_str(), "a");
  if (!f.file_) throw IoError(path + ": cannot append: " + std::strerror(errno));
  f.path_ = path;
  f.columns_ = columns.size();
  f.good_bytes_ = bytes;
  return f;
}

CsvFile::~CsvFile() {
  if (file_) std::fclose(file_);
}

CsvFile::CsvFile(CsvFile&& o) noexcept
    : file_(o.file_), path_(std::move(o.path_)), columns_(o.columns_), line_(std::move(o.line_)),
      good_bytes_(o.good_bytes_) {
  o.file_ = nullptr;
}

CsvFile& CsvFile::operator=(CsvFile&& o) noexcept {
  if (this != &o) {
    if (file_) std::fclose(file_);
    file_ = o.file_;
    path_ = std::move(o.path_);
    columns_ = o.columns_;
    good_bytes_ = o.good_bytes_;
    o.file_ = nullptr;
  }
  return *this;
}

void CsvFile::row(std::initializer_list<double> values) { row({}, std::span<const double>(values.begin(), values.size())); }

void CsvFile::row(std::string_view label, std::initializer_list<double> values) {
  row(label, std::span<const double>(values.begin(), values.size()));
}

void CsvFile::row(std::span<const double> values) { row({}, values); }

void CsvFile::row(std::string_view label, std::span<const double> values) {
  if (!file_) throw IoError(path_ + ": not open (an earlier write failed)");
  line_.assign(label);
  bool first = label.empty();
  for (double v : values) {
    if (!first) line_ += ',';
    first = false;
    fmt::format_to(std::back_inserter(line_), "{}", v);
  }
  line_ += '\n';
  if (std::fputs(line_.c_str(), file_) < 0) fail("write failed");
}

void CsvFile::fail(const char* what) {
  const std::string reason = std::strerror(errno);
  // Drop what stdio still buffers and whatever part of it reached the file.
  std::fclose(file_);
  file_ = nullptr;
  std::error_code ec;
  std::filesystem::resize_file(path_, good_bytes_, ec);
  throw IoError(path_ + ": " + what + ": " + reason);
}

void CsvFile::flush() {
  if (!file_) throw IoError(path_ + ": not open (an earlier write failed)");
  if (std::fflush(file_) != 0) fail("write failed");
  const long at = std::ftell(file_);
  if (at >= 0) good_bytes_ = static_cast<std::uint64_t>(at);
}

void CsvFile::sync() {
  flush();
  if (::fsync(::fileno(file_)) != 0) fail("fsync failed");
}

}  // namespace sprat
