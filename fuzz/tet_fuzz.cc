// The .tet encoding of tetrahedral meshes (docs/tet-format.md).
#include <string_view>

#include "ariso/meshes/tet_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)ariso::DecodeTet(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
