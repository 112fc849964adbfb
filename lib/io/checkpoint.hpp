#pragma once
// Checkpoint files: the complete state of a run in one versioned, checksummed
// binary file, written atomically (temp file, fsync, rename, fsync of the
// folder), so a crash at any moment leaves either the old or the new file.
//
// Layout: "SPRATCKP" | u32 format version | u32 0 | u64 payload bytes |
//         u64 FNV-1a of the payload | payload.
// The payload is a sequence of tagged sections written by each owner of
// state (World::save, the cyclic run, the output writer) and read back in
// the same order. Values are the machine's own bytes: a restart reproduces a
// run bit for bit only on the same platform, which is all a bitwise restart
// can promise anyway. Each array records its element size, so a build whose
// structs differ is refused instead of misread.
//
// The checksum is FNV-1a (64 bit), hand-written: none of the project's
// dependencies offers one, and it needs ten lines. It catches truncation and
// corruption, not tampering.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace sprat {

inline constexpr std::uint32_t kCheckpointVersion = 1;

// A checkpoint that cannot be used: the message names the file and why.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Values stored as their bytes: plain structs of numbers. Eigen's fixed-size
// vectors (and structs holding them) are not formally trivially copyable —
// they declare copy constructors — but they are standard-layout arrays of
// doubles owning nothing, which is what byte copies need.
template <class T>
concept Plain = std::is_standard_layout_v<T> && std::is_trivially_destructible_v<T> && !std::is_pointer_v<T>;

class CheckpointWriter {
 public:
  // A section starts with a four-letter tag that the reader checks.
  void section(const char (&tag)[5]) { bytes(tag, 4); }
  template <Plain T>
  void put(const T& v) {
    bytes(&v, sizeof(T));
  }
  template <Plain T>
  void put(std::span<const T> v) {
    put<std::uint64_t>(sizeof(T));
    put<std::uint64_t>(v.size());
    bytes(v.data(), v.size() * sizeof(T));
  }
  template <Plain T>
  void put(const std::vector<T>& v) {
    put(std::span<const T>(v));
  }
  void put(const std::string& s) { put(std::span<const char>(s)); }

  // Writes the file atomically; throws IoError naming the path on failure
  // (and removes the temp file).
  void commit(const std::filesystem::path& path) const;

 private:
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    payload_.insert(payload_.end(), b, b + n);
  }
  std::vector<unsigned char> payload_;
};

class CheckpointReader {
 public:
  // Reads and verifies the file; CheckpointError for a wrong magic, version,
  // size (truncated) or checksum.
  explicit CheckpointReader(const std::filesystem::path& path);

  void section(const char (&tag)[5]);
  template <Plain T>
  T get() {
    T v;
    bytes(&v, sizeof(T));
    return v;
  }
  template <Plain T>
  void get(T& v) {
    bytes(&v, sizeof(T));
  }
  template <Plain T>
  void get(std::vector<T>& v) {
    v.resize(array_size(sizeof(T)));
    bytes(v.data(), v.size() * sizeof(T));
  }
  // An array whose size the owner fixed already (e.g. particles built from
  // the scene): a different count is refused.
  template <Plain T>
  void get_exact(std::span<T> v, const char* what) {
    const std::size_t n = array_size(sizeof(T));
    if (n != v.size()) mismatch(what, n, v.size());
    bytes(v.data(), n * sizeof(T));
  }
  void get(std::string& s) {
    s.resize(array_size(1));
    bytes(s.data(), s.size());
  }
  const std::filesystem::path& path() const { return path_; }
  bool at_end() const { return at_ == payload_.size(); }
  // Throws CheckpointError "<path>: <what>".
  [[noreturn]] void fail(const std::string& what) const;

 private:
  void bytes(void* p, std::size_t n);
  std::size_t array_size(std::size_t element);
  [[noreturn]] void mismatch(const char* what, std::size_t found, std::size_t expected) const;
  std::filesystem::path path_;
  std::vector<unsigned char> payload_;
  std::size_t at_ = 0;
};

std::uint64_t fnv1a(std::span<const unsigned char> data, std::uint64_t h = 0xcbf29ce484222325ULL);

// Checkpoint files of a run folder: DIR/checkpoints/step-<12 digits>.ckpt.
std::filesystem::path checkpoint_folder(const std::filesystem::path& run_dir);
std::filesystem::path checkpoint_path(const std::filesystem::path& run_dir, std::uint64_t step);
// Newest first.
std::vector<std::filesystem::path> list_checkpoints(const std::filesystem::path& run_dir);
// Keeps the newest `keep` checkpoints (and removes stale temp files).
void prune_checkpoints(const std::filesystem::path& run_dir, int keep);

}  // namespace sprat
