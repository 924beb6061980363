// OpenEXR volumes (OpenEXR's own parser, then ours on its channels and
// attributes), with a 1 MiB sample cap (the inputs are small).
#include "ariso/volumes/exr_volume.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)ariso::ReadExrVolume(ariso::fuzz::AsFile(data, size, ".exr"), {.max_bytes = int64_t{1} << 20});
  return 0;
}
