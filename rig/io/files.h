#pragma once
// Files written so that a reader never sees half of one: a temporary name in the same folder,
// flushed, then renamed into place; and the check that a name taken from input cannot leave its
// folder.
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace rig::io {

/// A file could not be written (disk full, quota, file too large, permissions): the
/// message names the file and the system's reason.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Text written in pieces: formatters append to `buf` and call spill() after each row; a sink
/// that goes to a file writes the buffer out once it holds a chunk, so writing a series needs
/// a chunk of memory, not the whole file's text.
class TextSink {
 public:
  virtual ~TextSink() = default;
  std::string buf;
  virtual void spill() {}
};

/// A file written atomically: the text goes to a temporary name in the same folder in 64 KiB
/// chunks; commit() flushes it and renames it into place. Not committed (an exception, a
/// full disk): the temporary file is removed and `path` is untouched.
class AtomicFile final : public TextSink {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile() override;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void spill() override;
  void commit();

 private:
  void write_out();
  std::filesystem::path path_, tmp_;
  std::FILE* f_ = nullptr;
};

/// Writes `text` to `path` atomically (temporary file in the same folder, flush, rename).
void write_file_atomically(const std::filesystem::path& path, std::string_view text);

/// Checks that a name used in a path cannot leave its folder (no separators, no "..").
bool is_safe_path_component(const std::string& name);

}  // namespace rig::io
