// Region reads (volume_source.h) of volumes written by independent writers:
// region_volumes.py (python3-zarr v2 stores with blosc, zstd, gzip and no
// compressor, C and F order, removed chunks; sharded Zarr v3 arrays built
// byte by byte with the index at the end and at the start; NRRD files and
// raw files written with numpy, both byte orders, attached and detached;
// gzip NRRD and nibabel's NIfTI, read whole), and sharded stores written by
// WriteZarr. Every region (whole, 1-sample-thick slabs, the last sample,
// random boxes) equals the same sub-block of the whole volume as ReadVolume
// reads it, cut out here sample by sample. Also: a Zarr region reads only
// the chunks it overlaps, regions read from several threads at once, bad
// regions and truncated files, and resident memory while 64 regions of a
// 512 MiB mapped file are read.
#include "ariso/volumes/volume_source.h"

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ariso/base/resident_memory.h"
#include "ariso/volumes/raw.h"
#include "ariso/volumes/volume_io.h"
#include "ariso/volumes/zarr.h"
#include "io_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using ::ariso::testing::ExpectError;
using ::ariso::testing::RecordingMonitor;
using ::ariso::testing::SamplesOf;
using ::ariso::testing::TempDir;
using json = nlohmann::json;
using Index4 = std::array<int64_t, 4>;
using Region = std::pair<Index4, Index4>;

std::string RegionName(const Region& r) {
  return absl::StrCat("[", absl::StrJoin(r.first, ","), "] .. [", absl::StrJoin(r.second, ","), ")");
}

// The samples' bytes, as they are in memory.
std::string BytesOf(const Samples& samples) {
  return std::visit(
      [](const auto& v) { return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(v[0])); },
      samples);
}

struct Whole {
  VolumeShape shape;  // as the whole volume's grid has it
  std::string bytes;
};

Whole WholeOf(const Volume& v) {
  return std::visit(
      [](const auto& g) {
        Whole w;
        w.shape.dimension = g.kDim;
        w.shape.type = g.type();
        for (int a = 0; a < g.kDim; ++a) {
          w.shape.dims[a] = g.dims[a];
          w.shape.spacing[a] = g.spacing[a];
          w.shape.origin[a] = g.origin[a];
        }
        w.shape.index_to_world = g.index_to_world;
        w.bytes = BytesOf(g.samples);
        return w;
      },
      v);
}

// The region's samples cut out of the whole volume one sample at a time.
std::string SubBlock(const Whole& w, const Index4& lo, const Index4& hi) {
  const size_t size = ScalarSize(w.shape.type);
  const Index4& d = w.shape.dims;
  const int dim = w.shape.dimension;
  const int64_t t0 = dim == 4 ? lo[3] : 0, t1 = dim == 4 ? hi[3] : 1;
  std::string out;
  for (int64_t t = t0; t < t1; ++t) {
    for (int64_t z = lo[2]; z < hi[2]; ++z) {
      for (int64_t y = lo[1]; y < hi[1]; ++y) {
        for (int64_t x = lo[0]; x < hi[0]; ++x) {
          const int64_t i = ((t * d[2] + z) * d[1] + y) * d[0] + x;
          out.append(w.bytes, static_cast<size_t>(i) * size, size);
        }
      }
    }
  }
  return out;
}

Samples SamplesFromBytes(ScalarType type, const std::string& bytes) {
  return io_internal::WithScalarType(type, [&](auto zero) {
    std::vector<decltype(zero)> v(bytes.size() / sizeof(zero));
    std::memcpy(v.data(), bytes.data(), bytes.size());
    return Samples(std::move(v));
  });
}

// Reads the region and compares it with the whole volume's sub-block: dims,
// type, spacing, origin shifted by lo, index_to_world kept, samples, range.
void ExpectRegion(const VolumeSource& source, const Whole& whole, const Region& r, const std::string& what) {
  const auto& [lo, hi] = r;
  SCOPED_TRACE(absl::StrCat(what, " region ", RegionName(r)));
  const absl::StatusOr<Volume> got = source.ReadRegion(lo, hi);
  ASSERT_OK(got);
  const Whole g = WholeOf(*got);
  const int dim = whole.shape.dimension;
  ASSERT_EQ(g.shape.dimension, dim);
  EXPECT_EQ(g.shape.type, whole.shape.type);
  for (int a = 0; a < dim; ++a) {
    EXPECT_EQ(g.shape.dims[a], hi[a] - lo[a]) << "axis " << a;
    EXPECT_EQ(g.shape.spacing[a], whole.shape.spacing[a]) << "axis " << a;
    EXPECT_DOUBLE_EQ(g.shape.origin[a], whole.shape.origin[a] + static_cast<double>(lo[a]) * whole.shape.spacing[a])
        << "axis " << a;
  }
  EXPECT_EQ(g.shape.index_to_world, whole.shape.index_to_world);
  const std::string expected = SubBlock(whole, lo, hi);
  ASSERT_EQ(g.bytes.size(), expected.size());
  EXPECT_TRUE(g.bytes == expected) << "samples differ";
  const ValueRange want = ComputeValueRange(SamplesFromBytes(whole.shape.type, expected));
  const ValueRange range = std::visit([](const auto& grid) { return grid.range; }, *got);
  EXPECT_EQ(range.min, want.min);
  EXPECT_EQ(range.max, want.max);
  EXPECT_EQ(range.non_finite, want.non_finite);
}

// The whole volume, 1-sample-thick slabs at both ends and in the middle of
// each axis, the last sample, the first, then `random` random boxes.
std::vector<Region> RegionsOf(const VolumeShape& s, int random, uint32_t seed) {
  const int dim = s.dimension;
  Index4 zero{0, 0, 0, 0}, all = s.dims;
  std::vector<Region> out = {{zero, all}};
  for (int a = 0; a < dim; ++a) {
    for (int64_t at : {int64_t{0}, s.dims[a] / 2, s.dims[a] - 1}) {
      Region r{zero, all};
      r.first[a] = at;
      r.second[a] = at + 1;
      out.push_back(r);
    }
  }
  Region last{zero, all}, first{zero, zero};
  for (int a = 0; a < 4; ++a) {
    last.first[a] = s.dims[a] - 1;
    first.second[a] = 1;
  }
  out.push_back(last);
  out.push_back(first);
  std::mt19937 rng(seed);
  for (int k = 0; k < random; ++k) {
    Region r{zero, {1, 1, 1, 1}};
    for (int a = 0; a < dim; ++a) {
      r.first[a] = std::uniform_int_distribution<int64_t>(0, s.dims[a] - 1)(rng);
      r.second[a] = std::uniform_int_distribution<int64_t>(r.first[a] + 1, s.dims[a])(rng);
    }
    out.push_back(r);
  }
  return out;
}

// ------------------------------------------- volumes of independent writers

struct Entry {
  std::string name, path, kind, expected;
  bool big_endian = false;
  int64_t header_bytes = 0;
  std::vector<int64_t> dims;
  ScalarType type = ScalarType::kUint8;
};

RawFormat RawFormatOf(const Entry& e) {
  RawFormat f;
  f.dims = e.dims;
  f.type = e.type;
  f.big_endian = e.big_endian;
  f.header_bytes = e.header_bytes;
  return f;
}

absl::StatusOr<std::unique_ptr<VolumeSource>> Open(const Entry& e, const ReadOptions& options = {}) {
  if (e.kind == "raw") return OpenRawSource(e.path, RawFormatOf(e), options);
  return OpenVolumeSource(e.path, options);
}

absl::StatusOr<Volume> ReadWhole(const Entry& e) {
  if (e.kind == "raw") return ReadRaw(e.path, RawFormatOf(e));
  return ReadVolume(e.path);
}

class IndependentVolumes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string dir = TempDir();
    const auto r =
        testing::Run(absl::StrCat("/usr/bin/python3 ", ARISO_SOURCE_DIR, "/tests/volumes/region_volumes.py ", dir));
    if (r.exit_code != 0) {
      setup_error_ = new std::string(r.err);
      return;
    }
    entries_ = new std::vector<Entry>();
    for (const json& j : json::parse(testing::ReadFile(dir + "/manifest.json"))) {
      Entry e;
      e.name = j["name"];
      e.path = j["path"];
      e.kind = j["kind"];
      e.expected = j["expected"];
      e.dims = j["dims"].get<std::vector<int64_t>>();
      e.type = *ParseScalarType(j["type"].get<std::string>());
      e.big_endian = j.value("big_endian", false);
      e.header_bytes = j.value("header_bytes", int64_t{0});
      entries_->push_back(e);
    }
  }
  void SetUp() override {
    ASSERT_EQ(setup_error_, nullptr) << "region_volumes.py failed: " << *setup_error_;
    ASSERT_NE(entries_, nullptr);
  }
  static const Entry& Named(const std::string& name) {
    for (const Entry& e : *entries_) {
      if (e.name == name) return e;
    }
    ADD_FAILURE() << "no volume " << name;
    return entries_->front();
  }

  static inline std::vector<Entry>* entries_ = nullptr;
  static inline std::string* setup_error_ = nullptr;
};

TEST_F(IndependentVolumes, EveryRegionEqualsTheSubBlockOfTheWholeVolume) {
  std::set<std::string> kinds;
  for (const Entry& e : *entries_) {
    SCOPED_TRACE(e.name);
    kinds.insert(e.kind);
    const absl::StatusOr<Volume> whole_volume = ReadWhole(e);
    ASSERT_OK(whole_volume);
    const Whole whole = WholeOf(*whole_volume);
    // The reader agrees with the writer (the fill value where chunks are missing).
    EXPECT_EQ(whole.shape.dims[0], e.dims[0]);
    EXPECT_EQ(whole.shape.type, e.type);
    EXPECT_TRUE(whole.bytes == testing::ReadFile(e.expected)) << "ReadVolume differs from the writer's samples";
    const auto source = Open(e);
    ASSERT_OK(source);
    const VolumeShape& shape = (*source)->shape();
    EXPECT_EQ(shape.dimension, whole.shape.dimension);
    EXPECT_EQ(shape.dims, whole.shape.dims);
    EXPECT_EQ(shape.type, whole.shape.type);
    EXPECT_EQ(shape.spacing, whole.shape.spacing);
    EXPECT_EQ(shape.origin, whole.shape.origin);
    EXPECT_EQ(shape.index_to_world, whole.shape.index_to_world);
    EXPECT_EQ(shape.index_to_world.has_value(), e.kind == "nifti");
    for (int a = 0; a < shape.dimension; ++a) {
      EXPECT_EQ(shape.chunk[a] > 0, e.kind == "zarr") << "axis " << a;
    }
    for (const Region& r : RegionsOf(shape, 40, 7)) {
      ExpectRegion(**source, whole, r, e.name);
      if (::testing::Test::HasFailure()) return;
    }
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"nifti", "nrrd", "raw", "zarr"}));
}

TEST_F(IndependentVolumes, ZarrChunksAreTheInnerChunksInGridOrder) {
  // v2-blosc-C: chunks (z, y, x) = (8, 5, 7); v3-shard-end: inner (4, 4, 6).
  auto v2 = Open(Named("v2-blosc-C"));
  ASSERT_OK(v2);
  EXPECT_EQ((*v2)->shape().chunk, (Index4{7, 5, 8, 0}));
  auto v3 = Open(Named("v3-shard-end"));
  ASSERT_OK(v3);
  EXPECT_EQ((*v3)->shape().chunk, (Index4{6, 4, 4, 0}));
  auto v4 = Open(Named("v2-4d-zstd"));
  ASSERT_OK(v4);
  EXPECT_EQ((*v4)->shape().chunk, (Index4{6, 5, 4, 2}));
}

// A store that records the keys and the bytes that were fetched.
class CountingStore : public ZarrStore {
 public:
  explicit CountingStore(std::string root) : local_(std::move(root)) {}
  std::string Name(std::string_view key) const override { return local_.Name(key); }
  absl::StatusOr<std::optional<int64_t>> Size(std::string_view key) override { return local_.Size(key); }
  absl::StatusOr<std::optional<std::string>> Get(std::string_view key, int64_t offset, int64_t length) override {
    auto got = local_.Get(key, offset, length);
    std::lock_guard<std::mutex> lock(mu_);
    ++gets_[std::string(key)];
    if (got.ok() && got->has_value()) bytes_ += static_cast<int64_t>((*got)->size());
    return got;
  }
  std::map<std::string, int> gets() {
    std::lock_guard<std::mutex> lock(mu_);
    return gets_;
  }
  int64_t bytes() {
    std::lock_guard<std::mutex> lock(mu_);
    return bytes_;
  }
  void Reset() {
    std::lock_guard<std::mutex> lock(mu_);
    gets_.clear();
    bytes_ = 0;
  }

 private:
  LocalZarrStore local_;
  std::mutex mu_;
  std::map<std::string, int> gets_;
  int64_t bytes_ = 0;
};

TEST_F(IndependentVolumes, AZarrRegionReadsOnlyTheChunksItOverlaps) {
  // v2-gzip-C: shape (23, 17, 29) in chunks of 9^3, keys "z.y.x".
  {
    const Entry& e = Named("v2-gzip-C");
    auto store = std::make_shared<CountingStore>(e.path);
    auto source = OpenZarrSource(store, "");
    ASSERT_OK(source);
    store->Reset();
    ASSERT_OK((*source)->ReadRegion({10, 10, 10, 0}, {13, 12, 18, 1}));  // inside chunk (1, 1, 1)
    EXPECT_EQ(store->gets(), (std::map<std::string, int>{{"1.1.1", 1}}));
    store->Reset();
    ASSERT_OK((*source)->ReadRegion({8, 0, 20, 0}, {10, 1, 21, 1}));  // x 8..9 spans chunks 0 and 1
    EXPECT_EQ(store->gets(), (std::map<std::string, int>{{"2.0.0", 1}, {"2.0.1", 1}}));
  }
  // v3-shard-end: shards (16, 8, 12) of inner chunks (4, 4, 6): the index
  // and one inner chunk, not the shard.
  {
    const Entry& e = Named("v3-shard-end");
    auto store = std::make_shared<CountingStore>(e.path);
    auto source = OpenZarrSource(store, "");
    ASSERT_OK(source);
    store->Reset();
    // x 13..16, y 9..11, z 5..7: inner chunk (1, 2, 2) of the array, in shard (0, 1, 1).
    ASSERT_OK((*source)->ReadRegion({13, 9, 5, 0}, {17, 12, 8, 1}));
    EXPECT_EQ(store->gets(), (std::map<std::string, int>{{"c/0/1/1", 2}}));
    const auto shard_size = std::filesystem::file_size(e.path + "/c/0/1/1");
    const int64_t index_bytes = 16 * (4 * 2 * 2) + 4;
    EXPECT_GT(store->bytes(), index_bytes);
    EXPECT_LT(store->bytes(), index_bytes + static_cast<int64_t>(shard_size) / 4);
  }
}

TEST_F(IndependentVolumes, RegionsReadFromFourThreadsAtOnce) {
  for (const std::string name : {"v2-zstd-F", "v3-shard-start", "nrrd-big-detached", "raw-big", "nifti"}) {
    SCOPED_TRACE(name);
    const Entry& e = Named(name);
    const auto whole_volume = ReadWhole(e);
    ASSERT_OK(whole_volume);
    const Whole whole = WholeOf(*whole_volume);
    const auto source = Open(e);
    ASSERT_OK(source);
    std::atomic<int> bad{0};
    std::vector<std::thread> threads;
    for (uint32_t t = 0; t < 4; ++t) {
      threads.emplace_back([&, t] {
        for (const Region& r : RegionsOf(whole.shape, 25, 100 + t)) {
          const auto got = (*source)->ReadRegion(r.first, r.second);
          if (!got.ok() || BytesOf(SamplesOf(*got)) != SubBlock(whole, r.first, r.second)) ++bad;
        }
      });
    }
    for (std::thread& t : threads) t.join();
    EXPECT_EQ(bad.load(), 0);
  }
}

TEST_F(IndependentVolumes, RegionsOutsideOrEmptyAreInvalidArgument) {
  for (const std::string name : {"v2-blosc-C", "v3-shard-end", "nrrd-little", "raw-big", "nrrd-gzip", "v2-4d-zstd"}) {
    SCOPED_TRACE(name);
    const auto source = Open(Named(name));
    ASSERT_OK(source);
    const VolumeSource& s = **source;
    const Index4 d = s.shape().dims;
    const auto code = absl::StatusCode::kInvalidArgument;
    ExpectError(s.ReadRegion({-1, 0, 0, 0}, {1, 1, 1, 1}).status(), code, "reaches outside the volume");
    ExpectError(s.ReadRegion({0, 0, 0, 0}, {1, d[1] + 1, 1, 1}).status(), code, "reaches outside the volume");
    ExpectError(s.ReadRegion({0, 0, 3, 0}, {1, 1, 3, 1}).status(), code, "is empty (axis 2)");
    ExpectError(s.ReadRegion({0, 2, 0, 0}, {1, 1, 1, 1}).status(), code, "is empty (axis 1)");
    if (s.shape().dimension == 4) {
      ExpectError(s.ReadRegion({0, 0, 0, 0}, {1, 1, 1, d[3] + 1}).status(), code, "reaches outside");
      ExpectError(s.ReadRegion({0, 0, 0, 1}, {1, 1, 1, 1}).status(), code, "is empty (axis 3)");
    } else {
      // Entries past the dimension are not used.
      const auto got = s.ReadRegion({0, 0, 0, 5}, {2, 2, 2, -3});
      ASSERT_OK(got);
      EXPECT_EQ(VolumeDimension(*got), 3);
    }
  }
}

TEST_F(IndependentVolumes, VolumesAboveMaxBytesOpenButLargerRegionsAreRefused) {
  // 23 x 17 x 29 int16 samples: 22,678 bytes; regions of at most 1,000.
  const ReadOptions options{.max_bytes = 1000};
  for (const std::string name : {"v2-blosc-C", "nrrd-little"}) {
    SCOPED_TRACE(name);
    const auto source = Open(Named(name), options);
    ASSERT_OK(source);
    EXPECT_OK((*source)->ReadRegion({0, 0, 0, 0}, {10, 10, 5, 1}));  // 1,000 bytes
    ExpectError((*source)->ReadRegion({0, 0, 0, 0}, {10, 10, 6, 1}).status(), absl::StatusCode::kInvalidArgument,
                "more than the limit of 1000 bytes");
  }
  // Read whole at Open: the volume itself is refused.
  ExpectError(Open(Named("nrrd-gzip"), options).status(), absl::StatusCode::kInvalidArgument, "more than the limit");
}

TEST_F(IndependentVolumes, ZarrRegionReportsProgressPerChunkAndCancels) {
  const auto source = Open(Named("v2-gzip-C"));
  ASSERT_OK(source);
  RecordingMonitor progress;
  ASSERT_OK((*source)->ReadRegion({0, 0, 0, 0}, {10, 9, 9, 1}, &progress));  // x spans 2 chunks
  EXPECT_EQ(progress.fractions(), (std::vector<double>{0, 0.5, 1}));
  RecordingMonitor cancel(/*cancel=*/true);
  ExpectError((*source)->ReadRegion({0, 0, 0, 0}, {10, 9, 9, 1}, &cancel).status(), absl::StatusCode::kCancelled,
              "cancelled");
  const auto mapped = Open(Named("nrrd-little"));
  ASSERT_OK(mapped);
  ExpectError((*mapped)->ReadRegion({0, 0, 0, 0}, {10, 9, 9, 1}, &cancel).status(), absl::StatusCode::kCancelled,
              "cancelled");
}

// ------------------------------------------------- sharded, by WriteZarr

template <int D>
Grid<D> RandomGrid(const std::array<int64_t, D>& dims, uint32_t seed) {
  int64_t n = 1;
  for (int64_t d : dims) n *= d;
  std::mt19937 rng(seed);
  std::vector<uint16_t> v(static_cast<size_t>(n));
  for (auto& x : v) x = static_cast<uint16_t>(rng() % 3 == 0 ? 0 : rng());  // zeros: some inner chunks empty
  std::array<double, D> spacing{}, origin{};
  for (int a = 0; a < D; ++a) {
    spacing[a] = 0.5 + a;
    origin[a] = -2.0 * a;
  }
  auto g = MakeGrid<D>(dims, std::move(v), spacing, origin);
  EXPECT_TRUE(g.ok());
  return *g;
}

template <int D>
void ExpectShardedRegions(const Grid<D>& grid) {
  const std::string path = TempDir() + "/sharded.zarr";
  ASSERT_OK(WriteZarr(grid, path, {.chunk = 4, .chunks_per_shard = 2}));
  const auto source = OpenVolumeSource(path);
  ASSERT_OK(source);
  EXPECT_EQ((*source)->shape().chunk[0], 4);
  const Whole whole = WholeOf(Volume(grid));
  EXPECT_EQ((*source)->shape().dims, whole.shape.dims);
  EXPECT_EQ((*source)->shape().spacing, whole.shape.spacing);
  EXPECT_EQ((*source)->shape().origin, whole.shape.origin);
  for (const Region& r : RegionsOf(whole.shape, 40, 3)) {
    ExpectRegion(**source, whole, r, "WriteZarr");
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(VolumeSource, ShardedStoresOfWriteZarrReadByRegion) {
  ExpectShardedRegions(RandomGrid<3>({19, 13, 11}, 1));
  ExpectShardedRegions(RandomGrid<4>({9, 7, 10, 3}, 2));
}

TEST(VolumeSource, InMemorySourceCutsRegionsOfItsGrid) {
  const Grid<4> grid = RandomGrid<4>({6, 5, 4, 3}, 3);
  const auto source = InMemorySource(grid);
  const Whole whole = WholeOf(Volume(grid));
  EXPECT_EQ(source->shape().dims, whole.shape.dims);
  for (const Region& r : RegionsOf(whole.shape, 40, 4)) ExpectRegion(*source, whole, r, "in memory");
}

// ------------------------------------------------------------ bad files

std::string BigEndianInt16(int64_t count) { return std::string(static_cast<size_t>(2 * count), '\x01'); }

TEST(VolumeSource, TruncatedFilesFailAtOpen) {
  const std::string dir = TempDir();
  RawFormat format{
      .dims = {8, 8, 8}, .type = ScalarType::kInt16, .big_endian = true, .header_bytes = 16, .spacing = {}};
  testing::WriteFile(dir + "/short.raw", std::string(16, 'H') + BigEndianInt16(511));
  ExpectError(OpenRawSource(dir + "/short.raw", format).status(), absl::StatusCode::kDataLoss,
              "truncated: expected 1024 bytes of samples, got 1022");
  testing::WriteFile(dir + "/long.raw", std::string(16, 'H') + BigEndianInt16(513));
  ExpectError(OpenRawSource(dir + "/long.raw", format).status(), absl::StatusCode::kInvalidArgument, "2 extra bytes");
  ExpectError(OpenRawSource(dir + "/missing.raw", format).status(), absl::StatusCode::kNotFound, "missing.raw");
  const std::string header = "NRRD0004\ntype: short\ndimension: 3\nsizes: 8 8 8\nendian: big\nencoding: raw\n";
  testing::WriteFile(dir + "/short.nrrd", header + "\n" + BigEndianInt16(500));
  ExpectError(OpenVolumeSource(dir + "/short.nrrd").status(), absl::StatusCode::kDataLoss,
              "truncated: expected 1024 bytes of samples, got 1000");
  testing::WriteFile(dir + "/short.nhdr", header + "data file: short.data\n");
  testing::WriteFile(dir + "/short.data", BigEndianInt16(511));
  ExpectError(OpenVolumeSource(dir + "/short.nhdr").status(), absl::StatusCode::kDataLoss, "short.data: truncated");
  // A header that claims 2^40 samples fails as quickly, allocating nothing.
  testing::WriteFile(
      dir + "/lie.nrrd",
      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16384 16384 4096\nencoding: raw\n\n" + std::string(100, 'x'));
  ExpectError(OpenVolumeSource(dir + "/lie.nrrd").status(), absl::StatusCode::kDataLoss, "truncated");
  // What stays intact opens and reads.
  testing::WriteFile(dir + "/ok.nhdr", header + "data file: ok.data\n");
  testing::WriteFile(dir + "/ok.data", BigEndianInt16(512));
  const auto ok = OpenVolumeSource(dir + "/ok.nhdr");
  ASSERT_OK(ok);
  const auto region = (*ok)->ReadRegion({7, 7, 7, 0}, {8, 8, 8, 1});
  ASSERT_OK(region);
  EXPECT_EQ(std::get<Grid<3>>(*region).Value(0), 0x0101);
}

// ------------------------------------------------------------- memory

// Sample i of the memory test's volume.
uint16_t MemoryTestValue(uint64_t i) { return static_cast<uint16_t>((i * 2654435761u) >> 13); }

// RssFile of /proc/self/status: the file pages mapped and resident.
int64_t ResidentFileBytes() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("RssFile:", 0) == 0) return std::stoll(line.substr(8)) * 1024;
  }
  return -1;
}

#if defined(__SANITIZE_ADDRESS__)
// ASan keeps freed blocks in a quarantine (256 MiB): the peak then follows
// the regions freed, not the mapping.
constexpr bool kFreedMemoryIsKept = true;
#else
constexpr bool kFreedMemoryIsKept = false;
#endif

TEST(VolumeSource, MappedRegionsKeepResidentMemoryFarBelowTheFile) {
  // 1024 x 512 x 512 big-endian uint16 samples: 512 MiB, written here byte
  // by byte, read as 64 bricks of 256 x 128 x 128 (8 MiB each).
  const Index4 dims{1024, 512, 512, 1};
  const int64_t count = dims[0] * dims[1] * dims[2];
  const std::string path = TempDir() + "/big.nrrd";
  {
    std::ofstream out(path, std::ios::binary);
    out << "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 1024 512 512\nendian: big\nencoding: raw\n\n";
    std::string slab(size_t{4} << 20, '\0');
    for (int64_t i = 0; i < count;) {
      const int64_t n = std::min<int64_t>(count - i, static_cast<int64_t>(slab.size() / 2));
      for (int64_t k = 0; k < n; ++k) {
        const uint16_t v = MemoryTestValue(static_cast<uint64_t>(i + k));
        slab[static_cast<size_t>(2 * k)] = static_cast<char>(v >> 8);
        slab[static_cast<size_t>(2 * k + 1)] = static_cast<char>(v & 0xff);
      }
      out.write(slab.data(), 2 * n);
      i += n;
    }
    ASSERT_TRUE(out.good());
  }
  const auto source = OpenVolumeSource(path);
  ASSERT_OK(source);
  ReleaseFreeMemory();
  const int64_t before = ResidentBytes();
  if (!ResetPeakResident() || before < 0) GTEST_SKIP() << "/proc/self/clear_refs or VmRSS not available";
  const int64_t file_pages_before = ResidentFileBytes();
  int64_t max_file_pages = file_pages_before;
  int64_t bad = 0;
  for (int64_t bz = 0; bz < 4; ++bz) {
    for (int64_t by = 0; by < 4; ++by) {
      for (int64_t bx = 0; bx < 4; ++bx) {
        const Index4 lo{256 * bx, 128 * by, 128 * bz, 0};
        const Index4 hi{lo[0] + 256, lo[1] + 128, lo[2] + 128, 1};
        const auto brick = (*source)->ReadRegion(lo, hi);
        ASSERT_OK(brick);
        max_file_pages = std::max(max_file_pages, ResidentFileBytes());
        const auto& v = std::get<std::vector<uint16_t>>(std::get<Grid<3>>(*brick).samples);
        size_t k = 0;
        for (int64_t z = lo[2]; z < hi[2]; ++z) {
          for (int64_t y = lo[1]; y < hi[1]; ++y) {
            const int64_t row = (z * dims[1] + y) * dims[0];
            for (int64_t x = lo[0]; x < hi[0]; ++x) bad += v[k++] != MemoryTestValue(static_cast<uint64_t>(row + x));
          }
        }
      }
    }
  }
  const int64_t growth = PeakResidentBytes() - before;
  const int64_t file_growth = max_file_pages - file_pages_before;
  std::filesystem::remove(path);
  EXPECT_EQ(bad, 0);
  std::cout << "reading 64 regions of 8 MiB of a 512 MiB mapped file: VmHWM grew by " << growth / 1024
            << " KiB, RssFile after a region by at most " << file_growth / 1024 << " KiB\n";
  RecordProperty("hwm_growth_kib", static_cast<int>(growth / 1024));
  RecordProperty("rss_file_growth_kib", static_cast<int>(file_growth / 1024));
  // Without releasing, the file's 512 MiB end up resident.
  EXPECT_LT(file_growth, int64_t{16} << 20);
  if (!kFreedMemoryIsKept) {
    EXPECT_LT(growth, int64_t{48} << 20);
  }
}

}  // namespace
}  // namespace ariso
