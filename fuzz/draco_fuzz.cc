// Draco meshes as clients decode the server's answers: the first byte
// splits the rest into up to 4 parts (ExtractRequest.draco_parts), decoded
// and welded; also the whole as one stream.
#include <string_view>
#include <vector>

#include "ariso/meshes/draco_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  (void)ariso::DecodeDraco(bytes);
  const size_t parts = 1 + data[0] % 4;
  std::vector<uint64_t> sizes;
  for (size_t k = 0; k < parts; ++k) sizes.push_back(bytes.size() * (k + 1) / parts - bytes.size() * k / parts);
  (void)ariso::DecodeDracoParts(bytes, sizes);
  return 0;
}
