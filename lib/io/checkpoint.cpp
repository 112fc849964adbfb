#include "io/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <fstream>

#include <fmt/format.h>

#include "io/csv.hpp"

namespace sprat {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'S', 'P', 'R', 'A', 'T', 'C', 'K', 'P'};
constexpr std::size_t kHeader = 8 + 4 + 4 + 8 + 8;

std::string system_error(const std::string& what) { return what + ": " + std::strerror(errno); }

// Writes all of `data` to fd; false on any failure (errno set).
bool write_all(int fd, const unsigned char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

void sync_folder(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // best effort: the rename itself has happened
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

std::uint64_t fnv1a(std::span<const unsigned char> data, std::uint64_t h) {
  for (const unsigned char b : data) {
    h ^= b;
    h *= 0x100000001b3ULL;
  }
  return h;
}

void CheckpointWriter::commit(const fs::path& path) const {
  std::vector<unsigned char> head(kHeader);
  const std::uint32_t version = kCheckpointVersion, zero = 0;
  const std::uint64_t size = payload_.size(), sum = fnv1a(payload_);
  std::memcpy(head.data(), kMagic, 8);
  std::memcpy(head.data() + 8, &version, 4);
  std::memcpy(head.data() + 12, &zero, 4);
  std::memcpy(head.data() + 16, &size, 8);
  std::memcpy(head.data() + 24, &sum, 8);

  const fs::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(system_error(tmp.string() + ": cannot write the checkpoint"));
  const bool ok = write_all(fd, head.data(), head.size()) && write_all(fd, payload_.data(), payload_.size()) &&
                  ::fsync(fd) == 0;
  const std::string error = ok ? "" : system_error(tmp.string() + ": writing the checkpoint failed");
  ::close(fd);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string what = ok ? system_error(path.string() + ": cannot rename the new checkpoint into place") : error;
    std::error_code ignored;
    fs::remove(tmp, ignored);  // no half-written checkpoint is left behind
    throw IoError(what);
  }
  sync_folder(path.parent_path());
}

CheckpointReader::CheckpointReader(const fs::path& path) : path_(path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(std::string("cannot read: ") + std::strerror(errno));
  std::vector<unsigned char> head(kHeader);
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  if (in.gcount() != static_cast<std::streamsize>(kHeader)) fail("truncated (shorter than the header)");
  if (std::memcmp(head.data(), kMagic, 8) != 0) fail("not a sprat checkpoint (wrong magic bytes)");
  std::uint32_t version = 0;
  std::uint64_t size = 0, sum = 0;
  std::memcpy(&version, head.data() + 8, 4);
  std::memcpy(&size, head.data() + 16, 8);
  std::memcpy(&sum, head.data() + 24, 8);
  if (version != kCheckpointVersion)
    fail(fmt::format("written in checkpoint format version {}; this sprat reads version {}", version,
                     kCheckpointVersion));
  std::error_code ec;
  const auto file_size = fs::file_size(path, ec);
  if (ec || file_size != kHeader + size)
    fail(fmt::format("truncated or padded: {} bytes, the header promises {}", ec ? 0 : file_size, kHeader + size));
  payload_.resize(size);
  in.read(reinterpret_cast<char*>(payload_.data()), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) fail("truncated while reading");
  if (fnv1a(payload_) != sum) fail("bad checksum (the file is corrupted)");
}

void CheckpointReader::fail(const std::string& what) const { throw CheckpointError(path_.string() + ": " + what); }

void CheckpointReader::bytes(void* p, std::size_t n) {
  if (n > payload_.size() - at_) fail("ends early (written by a different sprat build?)");
  if (n == 0) return;  // an empty array: p may be null, which memcpy must not see
  std::memcpy(p, payload_.data() + at_, n);
  at_ += n;
}

void CheckpointReader::section(const char (&tag)[5]) {
  char found[4];
  bytes(found, 4);
  if (std::memcmp(found, tag, 4) != 0)
    fail(fmt::format("expected section \"{}\", found \"{}\" (written by a different sprat build?)", tag,
                     std::string(found, 4)));
}

std::size_t CheckpointReader::array_size(std::size_t element) {
  const auto stored = get<std::uint64_t>();
  if (stored != element)
    fail(fmt::format("an array of {}-byte elements where this build expects {} bytes (written by a different sprat "
                     "build)",
                     stored, element));
  const auto n = get<std::uint64_t>();
  if (n > (payload_.size() - at_) / std::max<std::size_t>(1, element)) fail("ends early inside an array");
  return static_cast<std::size_t>(n);
}

void CheckpointReader::mismatch(const char* what, std::size_t found, std::size_t expected) const {
  fail(fmt::format("holds {} {} where the run's scene has {}", found, what, expected));
}

fs::path checkpoint_folder(const fs::path& run_dir) { return run_dir / "checkpoints"; }

fs::path checkpoint_path(const fs::path& run_dir, std::uint64_t step) {
  return checkpoint_folder(run_dir) / fmt::format("step-{:012d}.ckpt", step);
}

std::vector<fs::path> list_checkpoints(const fs::path& run_dir) {
  std::vector<fs::path> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(checkpoint_folder(run_dir), ec)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("step-") && name.ends_with(".ckpt")) found.push_back(e.path());
  }
  std::sort(found.begin(), found.end(), std::greater<>());  // zero-padded names: newest first
  return found;
}

void prune_checkpoints(const fs::path& run_dir, int keep) {
  const std::vector<fs::path> all = list_checkpoints(run_dir);
  std::error_code ec;
  for (std::size_t k = static_cast<std::size_t>(std::max(keep, 1)); k < all.size(); ++k) fs::remove(all[k], ec);
  for (const auto& e : fs::directory_iterator(checkpoint_folder(run_dir), ec))
    if (e.path().extension() == ".tmp") fs::remove(e.path(), ec);
}

}  // namespace sprat
