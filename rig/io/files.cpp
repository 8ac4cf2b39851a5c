#include "rig/io/files.h"

#include <cerrno>
#include <cstring>
#include <system_error>

namespace rig::io {

namespace {
constexpr std::size_t kChunkBytes = 64 * 1024;
}  // namespace

AtomicFile::AtomicFile(std::filesystem::path path) : path_(std::move(path)) {
  std::string tmp_name = path_.filename().string();
  tmp_name.insert(0, 1, '.');
  tmp_name.append(fmt::format(".tmp{}", ::getpid()));
  tmp_ = path_.parent_path() / tmp_name;
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) throw WriteError("cannot write " + tmp_.string() + ": " + std::strerror(errno));
  buf.reserve(kChunkBytes + 4096);
}

AtomicFile::~AtomicFile() {
  if (f_) {
    std::fclose(f_);
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
}

void AtomicFile::spill() {
  if (buf.size() >= kChunkBytes) write_out();
}

void AtomicFile::write_out() {
  if (!buf.empty() && std::fwrite(buf.data(), 1, buf.size(), f_) != buf.size())
    throw WriteError("write failed: " + tmp_.string() + ": " + std::strerror(errno) +
                     " (disk full?)");
  buf.clear();
}

void AtomicFile::commit() {
  write_out();
  const bool ok = std::fflush(f_) == 0;
  const int err = errno;
  std::fclose(f_);
  f_ = nullptr;
  if (!ok) {
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
    throw WriteError("write failed: " + tmp_.string() + ": " + std::strerror(err) +
                     " (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) {
    std::filesystem::remove(tmp_, ec);
    throw WriteError("cannot rename " + tmp_.string() + " to " + path_.filename().string() + ": " +
                     ec.message());
  }
}

void write_file_atomically(const std::filesystem::path& path, std::string_view text) {
  AtomicFile f(path);
  f.buf.assign(text);
  f.commit();
}

bool is_safe_path_component(const std::string& name) {
  if (name.empty() || name == "." || name == ".." || name.size() > 128) return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) return false;
  }
  return true;
}

}  // namespace rig::io
