// Zarr v3 stores built by hand here (zarr.json and chunk files written with
// zstd and zlib directly, shard indexes with our own crc32c), read by
// ReadZarr / ReadVolume: plain chunks with both key encodings, transpose,
// big endian, sharding with the index at the end and at the start, empty
// inner chunks and missing shards, OME-Zarr 0.5 groups; bad stores refused
// with the array and the chunk named; WriteZarr read back.
#include "ariso/volumes/zarr.h"

#include <zstd.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "ariso/volumes/volume_io.h"
#include "io_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using ::ariso::testing::EncodeSamples;
using ::ariso::testing::ExpectError;
using ::ariso::testing::Gzip;
using ::ariso::testing::RecordingMonitor;
using ::ariso::testing::TempDir;
using json = nlohmann::json;
using Shape = std::vector<int64_t>;
using Codec = std::function<std::string(const std::string&)>;

std::string Zstd(const std::string& raw) {
  std::string out(ZSTD_compressBound(raw.size()), '\0');
  out.resize(ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), 3));
  return out;
}
std::string Identity(const std::string& raw) { return raw; }

// The test pattern: sample (z, y, x) is 100 z + 10 y + x.
double PatternValue(const Shape& p) { return static_cast<double>(100 * p[0] + 10 * p[1] + p[2]); }

// One chunk's bytes: C order over the chunk shape permuted by `perm` (stored
// axis j is array axis perm[j]), samples outside the array are `fill`.
template <class T>
std::string ChunkBytes(const Shape& shape, const Shape& chunk, const Shape& origin, const std::vector<int>& perm,
                       bool big_endian, T fill) {
  std::vector<T> values;
  Shape idx(3, 0), stored = {chunk[perm[0]], chunk[perm[1]], chunk[perm[2]]};
  for (idx[0] = 0; idx[0] < stored[0]; ++idx[0]) {
    for (idx[1] = 0; idx[1] < stored[1]; ++idx[1]) {
      for (idx[2] = 0; idx[2] < stored[2]; ++idx[2]) {
        Shape p(3);
        bool inside = true;
        for (int j = 0; j < 3; ++j) {
          p[perm[j]] = origin[perm[j]] + idx[j];
          inside = inside && p[perm[j]] < shape[perm[j]];
        }
        values.push_back(inside ? static_cast<T>(PatternValue(p)) : fill);
      }
    }
  }
  return EncodeSamples(values, big_endian);
}

class Store {
 public:
  Store() : dir_(TempDir() + "/store" + std::to_string(counter_++)) { std::filesystem::create_directories(dir_); }
  const std::string& dir() const { return dir_; }
  void Put(const std::string& key, const std::string& bytes) const {
    const std::filesystem::path path = std::filesystem::path(dir_) / key;
    std::filesystem::create_directories(path.parent_path());
    testing::WriteFile(path.string(), bytes);
  }
  void PutJson(const std::string& key, const json& j) const { Put(key, j.dump()); }

 private:
  static inline int counter_ = 0;
  std::string dir_;
};

json BytesCodec(bool big) { return {{"name", "bytes"}, {"configuration", {{"endian", big ? "big" : "little"}}}}; }

json ArrayJson(const Shape& shape, const Shape& chunks, const std::string& type, const std::vector<json>& codecs,
               const json& fill = 0, const json& key_encoding = json()) {
  json j = {{"zarr_format", 3},
            {"node_type", "array"},
            {"shape", shape},
            {"data_type", type},
            {"chunk_grid", {{"name", "regular"}, {"configuration", {{"chunk_shape", chunks}}}}},
            {"fill_value", fill},
            {"codecs", json(codecs)},
            {"attributes", json::object()}};
  j["chunk_key_encoding"] =
      key_encoding.is_null() ? json{{"name", "default"}, {"configuration", {{"separator", "/"}}}} : key_encoding;
  return j;
}

// Checks the grid against the pattern; samples where `is_fill(z, y, x)` hold `fill`.
void ExpectPattern(const absl::StatusOr<Volume>& v, const Shape& shape, double fill = 0,
                   const std::function<bool(const Shape&)>& is_fill = nullptr) {
  ASSERT_TRUE(v.ok()) << v.status();
  ASSERT_EQ(v->index(), 0u);
  const Grid<3>& g = std::get<Grid<3>>(*v);
  ASSERT_EQ(g.dims, (std::array<int64_t, 3>{shape[2], shape[1], shape[0]}));
  int bad = 0;
  for (int64_t z = 0; z < shape[0]; ++z) {
    for (int64_t y = 0; y < shape[1]; ++y) {
      for (int64_t x = 0; x < shape[2]; ++x) {
        const Shape p = {z, y, x};
        const double want = is_fill && is_fill(p) ? fill : PatternValue(p);
        const double got = g.Value(g.Index({x, y, z}));
        if (got != want && bad++ < 5) ADD_FAILURE() << "at z y x " << z << " " << y << " " << x << ": " << got;
      }
    }
  }
  EXPECT_EQ(bad, 0);
}

// Writes every chunk of a (5, 6, 7) int16 array in chunks of (2, 3, 4).
template <class T>
void PutChunks(const Store& s, const std::string& prefix, const Shape& shape, const Shape& chunks,
               const std::vector<int>& perm, bool big, const Codec& codec, char sep = '/', bool c_prefix = true,
               const std::set<std::string>& skip = {}) {
  for (int64_t i = 0; i * chunks[0] < shape[0]; ++i) {
    for (int64_t j = 0; j * chunks[1] < shape[1]; ++j) {
      for (int64_t k = 0; k * chunks[2] < shape[2]; ++k) {
        const std::string sp(1, sep);
        const std::string key = absl::StrCat(c_prefix ? "c" + sp : "", i, sp, j, sp, k);
        if (skip.count(key)) continue;
        const Shape origin = {i * chunks[0], j * chunks[1], k * chunks[2]};
        s.Put(prefix + key, codec(ChunkBytes<T>(shape, chunks, origin, perm, big, T(0))));
      }
    }
  }
}

const Shape kShape = {5, 6, 7};
const Shape kChunks = {2, 3, 4};
const std::vector<int> kC = {0, 1, 2};

TEST(Crc32c, KnownValues) {
  EXPECT_EQ(Crc32c("123456789"), 0xE3069283u);
  EXPECT_EQ(Crc32c(""), 0u);
  EXPECT_EQ(Crc32c(std::string(32, '\0')), 0x8A9136AAu);
}

TEST(ZarrV3, PlainChunksWithZstdGzipAndBothKeyEncodings) {
  {
    Store s;
    s.PutJson("zarr.json", ArrayJson(kShape, kChunks, "int16", {BytesCodec(false), {{"name", "zstd"}}}));
    PutChunks<int16_t>(s, "", kShape, kChunks, kC, false, Zstd);
    ExpectPattern(ReadZarr(s.dir()), kShape);
    ExpectPattern(ReadVolume(s.dir()), kShape);                 // dispatch by folder content
    ExpectPattern(ReadVolume(s.dir() + "/zarr.json"), kShape);  // the metadata file stands for the folder
  }
  {
    Store s;
    s.PutJson("zarr.json", ArrayJson(kShape, kChunks, "float32",
                                     {BytesCodec(false), {{"name", "gzip"}, {"configuration", {{"level", 5}}}}}, 0,
                                     {{"name", "default"}, {"configuration", {{"separator", "."}}}}));
    PutChunks<float>(s, "", kShape, kChunks, kC, false, Gzip, '.');
    ExpectPattern(ReadZarr(s.dir()), kShape);
  }
  {
    Store s;
    s.PutJson("zarr.json", ArrayJson(kShape, kChunks, "uint16", {BytesCodec(false)}, 0, {{"name", "v2"}}));
    PutChunks<uint16_t>(s, "", kShape, kChunks, kC, false, Identity, '.', false);
    ExpectPattern(ReadZarr(s.dir()), kShape);
  }
}

TEST(ZarrV3, TransposeAndBigEndian) {
  for (const std::vector<int>& perm : {std::vector<int>{2, 1, 0}, std::vector<int>{1, 0, 2}, kC}) {
    for (const bool big : {false, true}) {
      SCOPED_TRACE(absl::StrCat("order ", perm[0], perm[1], perm[2], big ? " big" : " little"));
      Store s;
      json codecs = json::array();
      if (perm != kC) codecs.push_back({{"name", "transpose"}, {"configuration", {{"order", perm}}}});
      codecs.push_back(BytesCodec(big));
      codecs.push_back({{"name", "zstd"}, {"configuration", {{"level", 1}, {"checksum", false}}}});
      s.PutJson("zarr.json", ArrayJson(kShape, kChunks, "float64", codecs));
      PutChunks<double>(s, "", kShape, kChunks, perm, big, Zstd);
      ExpectPattern(ReadZarr(s.dir()), kShape);
      Store t;
      t.PutJson("zarr.json", ArrayJson(kShape, kChunks, "uint16", codecs));
      PutChunks<uint16_t>(t, "", kShape, kChunks, perm, big, Zstd);
      ExpectPattern(ReadZarr(t.dir()), kShape);
    }
  }
}

TEST(ZarrV3, MissingChunksHoldTheFillValue) {
  Store s;
  s.PutJson("zarr.json", ArrayJson(kShape, kChunks, "float32", {BytesCodec(false), "crc32c"}, "NaN"));
  const Codec with_crc = [](const std::string& raw) {
    const uint32_t crc = Crc32c(raw);
    std::string out = raw;
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>(crc >> (8 * i)));
    return out;
  };
  PutChunks<float>(s, "", kShape, kChunks, kC, false, with_crc, '/', true, {"c/1/1/0", "c/2/0/1"});
  const auto v = ReadZarr(s.dir());
  ASSERT_TRUE(v.ok()) << v.status();
  const Grid<3>& g = std::get<Grid<3>>(*v);
  // c/1/1/0: z 2..3, y 3..5, x 0..3 (24); c/2/0/1: z 4, y 0..2, x 4..6 (9).
  EXPECT_EQ(g.range.non_finite, 24 + 9);
  EXPECT_TRUE(std::isnan(g.Value(g.Index({0, 3, 2}))));
  EXPECT_EQ(g.Value(g.Index({4, 3, 2})), PatternValue({2, 3, 4}));
  // A wrong checksum is refused, naming the chunk.
  std::string bad = with_crc(ChunkBytes<float>(kShape, kChunks, {0, 0, 0}, kC, false, 0.0f));
  bad[0] ^= 1;
  s.Put("c/0/0/0", bad);
  ExpectError(ReadZarr(s.dir()).status(), absl::StatusCode::kInvalidArgument, "chunk 'c/0/0/0': crc32c mismatch");
}

// A shard of `shard` samples at `shard_origin` in inner chunks of `inner`:
// inner chunks (C order in the shard) listed in `empty` are left empty.
std::string ShardBytes(const Shape& shape, const Shape& shard, const Shape& inner, const Shape& shard_origin,
                       const Codec& codec, bool index_at_end, const std::set<int>& empty, int16_t fill) {
  const Shape per = {shard[0] / inner[0], shard[1] / inner[1], shard[2] / inner[2]};
  const int64_t n = per[0] * per[1] * per[2];
  const int64_t index_bytes = 16 * n + 4;
  std::vector<uint64_t> index(2 * n, ~uint64_t{0});
  std::string body;
  const int64_t base = index_at_end ? 0 : index_bytes;
  int e = 0;
  for (int64_t i = 0; i < per[0]; ++i) {
    for (int64_t j = 0; j < per[1]; ++j) {
      for (int64_t k = 0; k < per[2]; ++k, ++e) {
        const Shape origin = {shard_origin[0] + i * inner[0], shard_origin[1] + j * inner[1],
                              shard_origin[2] + k * inner[2]};
        if (empty.count(e) || origin[0] >= shape[0] || origin[1] >= shape[1] || origin[2] >= shape[2]) continue;
        const std::string packed = codec(ChunkBytes<int16_t>(shape, inner, origin, kC, false, fill));
        index[2 * e] = static_cast<uint64_t>(base) + body.size();
        index[2 * e + 1] = packed.size();
        body += packed;
      }
    }
  }
  std::string table = EncodeSamples(index, false);
  const uint32_t crc = Crc32c(table);
  for (int i = 0; i < 4; ++i) table.push_back(static_cast<char>(crc >> (8 * i)));
  return index_at_end ? body + table : table + body;
}

json ShardingCodec(const Shape& inner, const std::vector<json>& inner_codecs, bool at_end) {
  return {{"name", "sharding_indexed"},
          {"configuration",
           {{"chunk_shape", inner},
            {"codecs", json(inner_codecs)},
            {"index_codecs", {BytesCodec(false), {{"name", "crc32c"}}}},
            {"index_location", at_end ? "end" : "start"}}}};
}

TEST(ZarrV3, ShardedWithEmptyInnerChunksAndMissingShards) {
  const Shape shape = {9, 6, 7}, shard = {4, 6, 8}, inner = {2, 3, 4};
  for (const bool at_end : {true, false}) {
    for (const bool zstd : {true, false}) {
      SCOPED_TRACE(absl::StrCat(at_end ? "index at end" : "index at start", zstd ? ", zstd" : ", gzip"));
      Store s;
      const std::vector<json> inner_codecs = {BytesCodec(false), {{"name", zstd ? "zstd" : "gzip"}}};
      s.PutJson("zarr.json", ArrayJson(shape, shard, "int16", {ShardingCodec(inner, inner_codecs, at_end)}, -7));
      const Codec codec = zstd ? Codec(Zstd) : Codec(Gzip);
      // Shard 0: inner chunk 5 ((1, 0, 1): z 2..3, y 0..2, x 4..6) empty. Shard 1 missing. Shard 2: z 8 only.
      s.Put("c/0/0/0", ShardBytes(shape, shard, inner, {0, 0, 0}, codec, at_end, {5}, -7));
      s.Put("c/2/0/0", ShardBytes(shape, shard, inner, {8, 0, 0}, codec, at_end, {}, -7));
      RecordingMonitor monitor;
      ReadOptions options;
      options.monitor = &monitor;
      ExpectPattern(ReadZarr(s.dir(), options), shape, -7, [](const Shape& p) {
        return (p[0] >= 4 && p[0] < 8) || (p[0] >= 2 && p[0] < 4 && p[1] < 3 && p[2] >= 4);
      });
      ASSERT_FALSE(monitor.fractions().empty());
      EXPECT_EQ(monitor.stages().front(), "read");
      EXPECT_EQ(monitor.fractions().back(), 1.0);
    }
  }
}

TEST(ZarrV3, AMonitorCancelsBetweenChunks) {
  Store s;
  s.PutJson("zarr.json", ArrayJson(kShape, kChunks, "int16", {BytesCodec(false)}));
  PutChunks<int16_t>(s, "", kShape, kChunks, kC, false, Identity);
  RecordingMonitor monitor(/*cancel=*/true);
  ReadOptions options;
  options.monitor = &monitor;
  ExpectError(ReadZarr(s.dir(), options).status(), absl::StatusCode::kCancelled, "cancelled");
  // Without cancelling, progress reaches 1 in steps of chunks (3 x 2 x 2 of them).
  RecordingMonitor counting;
  options.monitor = &counting;
  ExpectPattern(ReadZarr(s.dir(), options), kShape);
  ASSERT_EQ(counting.fractions().size(), 13u);  // 0, then once per chunk
  EXPECT_EQ(counting.fractions().back(), 1.0);
}

TEST(ZarrV3, BadShardsAreRefusedNamingTheShard) {
  const Shape shape = {4, 6, 8}, inner = {2, 3, 4};
  Store s;
  s.PutJson("zarr.json", ArrayJson(shape, shape, "int16", {ShardingCodec(inner, {BytesCodec(false)}, true)}));
  const std::string good = ShardBytes(shape, shape, inner, {0, 0, 0}, Identity, true, {}, 0);
  s.Put("c/0/0/0", good);
  ExpectPattern(ReadZarr(s.dir()), shape);
  std::string bad = good;
  bad[bad.size() - 10] ^= 0x40;  // in the index
  s.Put("c/0/0/0", bad);
  ExpectError(ReadZarr(s.dir()).status(), absl::StatusCode::kInvalidArgument,
              "chunk 'c/0/0/0': shard index: crc32c mismatch");
  s.Put("c/0/0/0", good.substr(0, 100));
  ExpectError(ReadZarr(s.dir()).status(), absl::StatusCode::kInvalidArgument, "shorter than its index");
  // An entry pointing past the shard, with a valid checksum.
  std::vector<uint64_t> index(16, ~uint64_t{0});
  index[0] = 0;  // entry 0: the 48 bytes at 0
  index[1] = 48;
  index[2] = 1000;  // entry 1: offset 1000, 48 bytes
  index[3] = 48;
  std::string table = EncodeSamples(index, false);
  const uint32_t crc = Crc32c(table);
  for (int i = 0; i < 4; ++i) table.push_back(static_cast<char>(crc >> (8 * i)));
  s.Put("c/0/0/0", std::string(48, '\0') + table);
  ExpectError(ReadZarr(s.dir()).status(), absl::StatusCode::kInvalidArgument, "lies beyond the shard");
  // An inner chunk of the wrong size.
  index[1] = 40;
  index[2] = index[3] = ~uint64_t{0};
  table = EncodeSamples(index, false);
  const uint32_t crc2 = Crc32c(table);
  for (int i = 0; i < 4; ++i) table.push_back(static_cast<char>(crc2 >> (8 * i)));
  s.Put("c/0/0/0", std::string(48, '\0') + table);
  ExpectError(ReadZarr(s.dir()).status(), absl::StatusCode::kInvalidArgument,
              "chunk 'c/0/0/0' inner chunk '0,0,0': decodes to 40 bytes, expected 48");
}

TEST(ZarrV3, BadMetadataIsRefused) {
  const auto refused = [](const json& meta, const std::string& part) {
    Store s;
    s.PutJson("zarr.json", meta);
    ExpectError(ReadZarr(s.dir()).status(), absl::StatusCode::kInvalidArgument, part);
    const auto status = ReadZarr(s.dir()).status();
    EXPECT_NE(std::string(status.message()).find(s.dir()), std::string::npos) << status;
  };
  refused(ArrayJson(kShape, kChunks, "int16", {BytesCodec(false), {{"name", "lz5"}}}), "unknown codec 'lz5'");
  refused(ArrayJson(kShape, kChunks, "complex64", {BytesCodec(false)}), "data_type \"complex64\" is not supported");
  refused(ArrayJson(kShape, kChunks, "int64", {BytesCodec(false)}), "is not supported");
  refused(ArrayJson(kShape, kChunks, "int16", {{{"name", "zstd"}}}), "before the bytes codec");
  refused(ArrayJson(kShape, kChunks, "int16", json::array()), "no array-to-bytes codec");
  refused(ArrayJson(kShape, kChunks, "int16",
                    {{{"name", "transpose"}, {"configuration", {{"order", {0, 0, 1}}}}}, BytesCodec(false)}),
          "is not a permutation");
  refused(ArrayJson(kShape, kChunks, "int16", {ShardingCodec({3, 3, 4}, {BytesCodec(false)}, true)}),
          "does not divide the shard shape");
  refused(ArrayJson(kShape, kChunks, "int16", {BytesCodec(false)}, "zero"),
          "fill_value 'zero' is not an integer of type int16");
  refused(ArrayJson(kShape, kChunks, "uint8", {BytesCodec(false)}, 300), "is not a value of type uint8");
  refused(ArrayJson({int64_t{1} << 20, int64_t{1} << 20, int64_t{1} << 10}, kChunks, "uint8", {BytesCodec(false)}),
          "more than the limit");
  json no_grid = ArrayJson(kShape, kChunks, "int16", {BytesCodec(false)});
  no_grid["chunk_grid"]["name"] = "rectilinear";
  refused(no_grid, "chunk_grid 'rectilinear' is not supported");
  Store s;
  s.Put("zarr.json", "{\"zarr_format\": 3, \"node_type\": \"array\", ");
  ExpectError(ReadZarr(s.dir()).status(), absl::StatusCode::kInvalidArgument, "is not JSON");
  Store empty;
  ExpectError(ReadZarr(empty.dir()).status(), absl::StatusCode::kNotFound, "no Zarr metadata");
}

TEST(ZarrV3, WrongDecodedSizeAndCorruptChunks) {
  Store s;
  s.PutJson("zarr.json", ArrayJson(kShape, kChunks, "int16", {BytesCodec(false), {{"name", "zstd"}}}));
  PutChunks<int16_t>(s, "", kShape, kChunks, kC, false, Zstd);
  s.Put("c/1/1/0", Zstd(std::string(10, 'x')));
  ExpectError(ReadZarr(s.dir()).status(), absl::StatusCode::kInvalidArgument,
              "chunk 'c/1/1/0': decodes to 10 bytes, expected 48");
  std::string packed = Zstd(std::string(48, 'x'));
  s.Put("c/1/1/0", packed.substr(0, packed.size() - 3));
  ExpectError(ReadZarr(s.dir()).status(), absl::StatusCode::kInvalidArgument, "chunk 'c/1/1/0'");
  s.Put("c/1/1/0", "not zstd at all");
  ExpectError(ReadZarr(s.dir()).status(), absl::StatusCode::kInvalidArgument, "chunk 'c/1/1/0': corrupt zstd data");
}

json OmeGroup(const json& datasets, const json& axes) {
  return {{"zarr_format", 3},
          {"node_type", "group"},
          {"attributes", {{"ome", {{"version", "0.5"}, {"multiscales", {{{"axes", axes}, {"datasets", datasets}}}}}}}}};
}

TEST(OmeZarr, V3GroupLevelsScaleAndTranslation) {
  Store s;
  const json axes = {
      {{"name", "z"}, {"type", "space"}}, {{"name", "y"}, {"type", "space"}}, {{"name", "x"}, {"type", "space"}}};
  const json datasets = {
      {{"path", "s0"},
       {"coordinateTransformations",
        {{{"type", "scale"}, {"scale", {2.0, 0.5, 0.25}}}, {{"type", "translation"}, {"translation", {1, 2, 3}}}}}},
      {{"path", "s1"}, {"coordinateTransformations", {{{"type", "scale"}, {"scale", {4.0, 1.0, 0.5}}}}}}};
  s.PutJson("zarr.json", OmeGroup(datasets, axes));
  s.PutJson("s0/zarr.json", ArrayJson(kShape, kChunks, "int16", {BytesCodec(false), {{"name", "zstd"}}}));
  PutChunks<int16_t>(s, "s0/", kShape, kChunks, kC, false, Zstd);
  const Shape half = {3, 3, 4};
  s.PutJson("s1/zarr.json", ArrayJson(half, half, "int16", {BytesCodec(true)}));
  PutChunks<int16_t>(s, "s1/", half, half, kC, true, Identity);
  const auto v0 = ReadVolume(s.dir());
  ExpectPattern(v0, kShape);
  ASSERT_TRUE(v0.ok());
  EXPECT_EQ(testing::SpacingOf(*v0), (std::vector<double>{0.25, 0.5, 2.0}));
  EXPECT_EQ(testing::OriginOf(*v0), (std::vector<double>{3, 2, 1}));
  ReadOptions level1;
  level1.zarr_level = 1;
  const auto v1 = ReadVolume(s.dir(), level1);
  ExpectPattern(v1, half);
  ASSERT_TRUE(v1.ok());
  EXPECT_EQ(testing::SpacingOf(*v1), (std::vector<double>{0.5, 1.0, 4.0}));
  level1.zarr_level = 2;
  ExpectError(ReadVolume(s.dir(), level1).status(), absl::StatusCode::kInvalidArgument,
              "level 2 does not exist; the group has 2 levels");
  // A level on a plain array is refused.
  ExpectError(ReadZarr(s.dir() + "/s0", level1).status(), absl::StatusCode::kInvalidArgument, "not an OME-Zarr group");
}

TEST(OmeZarr, AxesThatAreNotAVolumeAreRefused) {
  Store s;
  const json axes = {
      {{"name", "y"}, {"type", "space"}}, {{"name", "x"}, {"type", "space"}}, {{"name", "z"}, {"type", "channel"}}};
  s.PutJson("zarr.json", OmeGroup({{{"path", "0"}}}, axes));
  s.PutJson("0/zarr.json", ArrayJson(kShape, kChunks, "int16", {BytesCodec(false)}));
  ExpectError(ReadZarr(s.dir()).status(), absl::StatusCode::kInvalidArgument, "axis 'z' comes after a space axis");
}

template <int D>
Grid<D> TestGrid(const std::array<int64_t, D>& dims) {
  int64_t n = 1;
  for (int64_t d : dims) n *= d;
  std::vector<uint16_t> v(static_cast<size_t>(n));
  for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<uint16_t>(i % 7 == 0 ? 0 : (i * 2654435761u) >> 20);
  // A zero block: inner chunks there are left empty.
  for (size_t i = 0; i < v.size() / 3; ++i) v[i] = 0;
  std::array<double, D> spacing{}, origin{};
  for (int a = 0; a < D; ++a) {
    spacing[a] = 0.5 + a;
    origin[a] = -3.0 + a;
  }
  auto g = MakeGrid<D>(dims, std::move(v), spacing, origin);
  EXPECT_TRUE(g.ok());
  return *g;
}

TEST(ZarrWriter, ShardedStoresReadBackEqual) {
  for (const std::string codec : {"zstd", "gzip"}) {
    const Grid<3> g = TestGrid<3>({19, 13, 11});
    const std::string path = TempDir() + "/w3-" + codec + ".zarr";
    ZarrWriteOptions options;
    options.chunk = 4;
    options.codec = codec;
    ASSERT_TRUE(WriteZarr(g, path, options).ok());
    const auto back = ReadVolume(path);
    ASSERT_TRUE(back.ok()) << back.status();
    const Grid<3>& b = std::get<Grid<3>>(*back);
    EXPECT_EQ(b.dims, g.dims);
    EXPECT_EQ(b.spacing, g.spacing);
    EXPECT_EQ(b.origin, g.origin);
    EXPECT_EQ(b.samples, g.samples);
    // Shards of 8^3 samples; the zero third of the volume left empty entries.
    EXPECT_TRUE(std::filesystem::is_regular_file(path + "/0/c/1/1/2"));
    const json meta = json::parse(testing::ReadFile(path + "/0/zarr.json"));
    EXPECT_EQ(meta["chunk_grid"]["configuration"]["chunk_shape"], json({8, 8, 8}));
    // Writing over it is refused.
    ExpectError(WriteZarr(g, path, options), absl::StatusCode::kAlreadyExists, "exists");
  }
  const Grid<4> g4 = TestGrid<4>({9, 7, 5, 3});
  const std::string path = TempDir() + "/w4.zarr";
  ASSERT_TRUE(WriteVolume(g4, path).ok());
  const auto back = ReadVolume(path);
  ASSERT_TRUE(back.ok()) << back.status();
  const Grid<4>& b = std::get<Grid<4>>(*back);
  EXPECT_EQ(b.dims, g4.dims);
  EXPECT_EQ(b.spacing, g4.spacing);
  EXPECT_EQ(b.origin, g4.origin);
  EXPECT_EQ(b.samples, g4.samples);
}

}  // namespace
}  // namespace ariso
