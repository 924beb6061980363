// The server's TOML catalog.
#include <string_view>

#include "catalog.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)ariso::server::ParseCatalog(std::string_view(reinterpret_cast<const char*>(data), size), "/nonexistent");
  return 0;
}
