// DICOM slices through the series reader, as a catalog entry on a folder
// reads them (ReadVolume on the folder): the input is two slice files, the
// first 4 bytes (little endian) the length of the first; both are written
// to this process's scratch folder, which is then read as a series with a
// 1 MiB sample cap. GDCM runs in the reader's child process: its
// assertions and crashes there are errors, counted (printed at exit); the
// child ending without an answer otherwise, and an abort or crash of this
// process, count as crashes.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "ariso/volumes/volume_io.h"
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
  const auto read = ariso::ReadVolume(folder, {.max_bytes = int64_t{1} << 20});
  // GDCM's assertions and crashes in the reader's child are contained:
  // counted, and printed at exit. The child ending any other way (a
  // sanitizer's report on our code, an exit without an answer) is a crash
  // of this target.
  static struct Tally {
    int64_t runs = 0, aborted = 0, crashed = 0;
    ~Tally() {
      std::fprintf(stderr, "dicom: %lld reads; GDCM asserted in the reader's child in %lld, crashed in %lld\n",
                   static_cast<long long>(runs), static_cast<long long>(aborted), static_cast<long long>(crashed));
    }
  } tally;
  ++tally.runs;
  const std::string message(read.ok() ? "" : read.status().message());
  if (message.find("the reader process died of SIGABRT") != std::string::npos) {
    ++tally.aborted;
  } else if (message.find("the reader process died of") != std::string::npos) {
    ++tally.crashed;
  } else if (message.find("the reader process") != std::string::npos) {
    std::fprintf(stderr, "%s\n", message.c_str());
    std::abort();
  }
  return 0;
}
