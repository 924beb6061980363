// NIfTI-1/2 headers and samples: the first byte picks .nii (even) or .nii.gz
// (odd), the rest is the file; a 1 MiB sample cap (the inputs are small).
#include "ariso/volumes/nifti.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const char* extension = (data[0] & 1) != 0 ? ".nii.gz" : ".nii";
  (void)ariso::ReadNifti(ariso::fuzz::AsFile(data + 1, size - 1, extension), {.max_bytes = int64_t{1} << 20});
  return 0;
}
