// DICOM slices through the series reader, as a catalog entry on a folder
// reads them (ReadVolume on the folder): the input is two slice files, the
// first 4 bytes (little endian) the length of the first; both are written
// to this process's scratch folder, which is then read as a series with a
// 1 MiB sample cap. Aborts count as crashes: GDCM asserts on malformed
// files that dicom_structure.h does not refuse first.
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>

#include "ariso/io/volume_io.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string folder = [] {
    const std::string dir = ariso::fuzz::ScratchPath(".dicom");
    std::filesystem::create_directories(dir);
    return dir;
  }();
  uint32_t first = 0;
  if (size >= 4) std::memcpy(&first, data, 4);
  const size_t rest = size >= 4 ? size - 4 : 0;
  const size_t a = std::min<size_t>(first, rest);
  const uint8_t* bytes = data + (size - rest);
  ariso::fuzz::WriteFile(folder + "/a.dcm", bytes, a);
  ariso::fuzz::WriteFile(folder + "/b.dcm", bytes + a, rest - a);
  (void)ariso::ReadVolume(folder, {.max_bytes = int64_t{1} << 20});
  return 0;
}
