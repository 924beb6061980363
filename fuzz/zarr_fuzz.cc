// Zarr metadata and chunk decoding: the input is a whole store held in memory
// (a ZarrStore of our own, no files), records of
//   [key length: 1 byte][key][value length: 3 bytes, little endian][value]
// (the last value is cut at the end of the input), read by ReadZarr with a
// 1 MiB sample cap. The corpus (make_corpus.sh) packs v2 stores written by
// python3-zarr, an OME-Zarr v2 group and ariso's own sharded v3 output.
#include <cstdint>
#include <map>
#include <string>

#include "ariso/volumes/zarr.h"

namespace {

class MemoryStore : public ariso::ZarrStore {
 public:
  std::map<std::string, std::string, std::less<>> values;

  std::string Name(std::string_view key) const override { return "mem:" + std::string(key); }
  absl::StatusOr<std::optional<int64_t>> Size(std::string_view key) override {
    const auto it = values.find(key);
    if (it == values.end()) return std::optional<int64_t>();
    return std::optional<int64_t>(static_cast<int64_t>(it->second.size()));
  }
  absl::StatusOr<std::optional<std::string>> Get(std::string_view key, int64_t offset, int64_t length) override {
    const auto it = values.find(key);
    if (it == values.end()) return std::optional<std::string>();
    const std::string& v = it->second;
    const size_t begin = std::min(v.size(), static_cast<size_t>(std::max<int64_t>(0, offset)));
    const size_t n = length < 0 ? v.size() - begin : std::min(v.size() - begin, static_cast<size_t>(length));
    return std::optional<std::string>(v.substr(begin, n));
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  MemoryStore store;
  size_t at = 0;
  int level = 0;
  if (size > 0) level = data[at++] % 3;
  while (at < size && store.values.size() < 256) {
    const size_t key_length = data[at++];
    if (size - at < key_length) break;
    std::string key(reinterpret_cast<const char*>(data + at), key_length);
    at += key_length;
    if (size - at < 3) break;
    size_t length = data[at] | data[at + 1] << 8 | data[at + 2] << 16;
    at += 3;
    length = std::min(length, size - at);
    store.values[key] = std::string(reinterpret_cast<const char*>(data + at), length);
    at += length;
  }
  (void)ariso::ReadZarr(store, "", {.max_bytes = int64_t{1} << 20, .zarr_level = level});
  return 0;
}
