#pragma once
// The file readers under fuzz take paths: each input is written to a file of this process in
// /dev/shm (memory) or the temporary folder, and overwritten by the next input.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace rig_fuzz {

inline std::filesystem::path temp_path(const std::string& name) {
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::is_directory("/dev/shm", ec)
                                        ? std::filesystem::path("/dev/shm")
                                        : std::filesystem::temp_directory_path();
  return dir / ("rig-fuzz-" + std::to_string(::getpid()) + "-" + name);
}

inline void write_file(const std::filesystem::path& p, std::string_view bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace rig_fuzz
