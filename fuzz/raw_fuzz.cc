// Raw volumes: the first 6 bytes choose the layout (dims 1..32 each, the
// sample type, endianness, a header to skip), the rest is the file.
#include "ariso/volumes/raw.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 6) return 0;
  ariso::RawFormat format;
  for (int a = 0; a < 3; ++a) format.dims.push_back(1 + data[a] % 32);
  format.type = static_cast<ariso::ScalarType>(data[3] % 8);
  format.big_endian = (data[4] & 1) != 0;
  format.header_bytes = data[5] % 16;
  (void)ariso::ReadRaw(ariso::fuzz::AsFile(data + 6, size - 6, ".raw"), format, {.max_bytes = int64_t{1} << 20});
  return 0;
}
