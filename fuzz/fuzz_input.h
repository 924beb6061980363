// What the fuzz targets share: the input as a file (the volume readers take
// paths), in a tmpfs folder, one file per process.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace ariso::fuzz {

// Writes `data` to `path`, replacing it.
inline void WriteFile(const std::string& path, const uint8_t* data, size_t size) {
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
}

// This process's scratch path ending in `extension`.
inline std::string ScratchPath(const char* extension) {
  static const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  return dir + "/ariso-fuzz-" + std::to_string(getpid()) + extension;
}

// Writes `data` to this process's scratch file and returns its path.
inline std::string AsFile(const uint8_t* data, size_t size, const char* extension) {
  const std::string path = ScratchPath(extension);
  WriteFile(path, data, size);
  return path;
}

}  // namespace ariso::fuzz
