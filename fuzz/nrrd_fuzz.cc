// NRRD headers and payloads (raw and gzip), with a 1 MiB sample cap (the inputs are small).
#include "ariso/volumes/nrrd.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)ariso::ReadNrrd(ariso::fuzz::AsFile(data, size, ".nrrd"), {.max_bytes = int64_t{1} << 20});
  return 0;
}
