// The .tet encoding (tet_codec.h): round trips within the stated error,
// keeps grid coordinates exact, and refuses every damaged buffer cleanly.
#include "ariso/meshes/tet_codec.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ariso/analysis/mesh_check.h"
#include "ariso/base/status_macros.h"
#include "ariso/base/synthetic.h"
#include "ariso/extract/isosurface.h"
#include "ariso/fourd/slice.h"
#include "ariso/meshes/mesh_io.h"
#include "test_util.h"

namespace ariso {
namespace {

absl::StatusOr<Mesh<4>> SpheresTets(bool full) {
  ARISO_ASSIGN_OR_RETURN(Volume volume, MakeSynthetic("moving-spheres", {24, 24, 24, 9}));
  Grid<4>& g = std::get<Grid<4>>(volume);
  g.spacing = {0.5, 0.5, 0.75, 2.0};
  g.origin = {-3, 1, 0.25, 10};
  ARISO_ASSIGN_OR_RETURN(Isosurface<4> iso, ExtractIsosurface(g, {.isovalue = 0.5, .full = full}));
  return std::move(iso.mesh);
}

TEST(TetCodec, RoundTripsWithinTheQuantizationError) {
  for (const bool full : {true, false}) {
    const absl::StatusOr<Mesh<4>> spheres = SpheresTets(full);
    ASSERT_OK(spheres);
    const Mesh<4>& m = *spheres;
    ASSERT_FALSE(m.simplices.empty());
    for (const int bits : {8, 12, 16, 24}) {
      SCOPED_TRACE(::testing::Message() << (full ? "full" : "adaptive") << ", " << bits << " bits");
      auto bytes = EncodeTet(m, {.position_bits = bits});
      ASSERT_TRUE(bytes.ok()) << bytes.status();
      auto back = DecodeTet(*bytes);
      ASSERT_TRUE(back.ok()) << back.status();
      EXPECT_EQ(back->simplices, m.simplices);
      EXPECT_EQ(back->grid_dims, m.grid_dims);
      EXPECT_EQ(back->spacing, m.spacing);
      EXPECT_EQ(back->origin, m.origin);
      ASSERT_EQ(back->positions.size(), m.positions.size());
      const PositionBox<4> box = PositionBounds(m, false);
      for (int a = 0; a < 4; ++a) {
        const double bound = (box.hi[a] - box.lo[a]) / (std::ldexp(1.0, bits) - 1);
        double worst = 0;
        for (size_t i = 0; i < m.positions.size(); ++i) {
          const double error = std::abs(static_cast<double>(back->positions[i][a]) - m.positions[i][a]);
          worst = std::max(worst, error);
          // Grid coordinates (integers) stay exact at any resolution that can hold them.
          if (bits >= 8 && m.positions[i][a] == std::floor(m.positions[i][a])) {
            ASSERT_EQ(back->positions[i][a], m.positions[i][a]) << "axis " << a;
          }
        }
        EXPECT_LT(worst, bound + 1e-6) << "axis " << a;
      }
      // The decoded mesh checks like the original: same topology, border faces included.
      EXPECT_EQ(AnalyzeMesh(*back), AnalyzeMesh(m));
      if (bits == 16) {
        const double per_tet = static_cast<double>(bytes->size()) / static_cast<double>(m.simplices.size());
        RecordProperty(full ? "bytes_per_tet_full" : "bytes_per_tet_adaptive", std::to_string(per_tet));
        EXPECT_LT(per_tet, 16.0);  // smaller than the indices alone in memory
      }
    }
  }
}

TEST(TetCodec, EmptyMeshRoundTrips) {
  Mesh<4> m;
  m.grid_dims = {3, 4, 5, 6};
  auto bytes = EncodeTet(m);
  ASSERT_TRUE(bytes.ok());
  auto back = DecodeTet(*bytes);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->positions.empty());
  EXPECT_EQ(back->grid_dims, m.grid_dims);
}

TEST(TetCodec, RefusesBadOptionsAndMeshes) {
  const absl::StatusOr<Mesh<4>> spheres = SpheresTets(true);
  ASSERT_OK(spheres);
  const Mesh<4>& m = *spheres;
  EXPECT_EQ(EncodeTet(m, {.position_bits = 3}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodeTet(m, {.position_bits = 25}).status().code(), absl::StatusCode::kInvalidArgument);
  Mesh<4> bad = m;
  bad.simplices[0][2] = static_cast<uint32_t>(bad.positions.size());
  EXPECT_EQ(EncodeTet(bad).status().code(), absl::StatusCode::kInvalidArgument);
}

// The .tet bytes of a small full-resolution moving-spheres isosurface.
std::string SmallFile() {
  auto volume = MakeSynthetic("moving-spheres", {10, 10, 10, 4});
  if (!volume.ok()) return "";
  auto iso = ExtractIsosurface(std::get<Grid<4>>(*volume), {.isovalue = 0.5, .full = true});
  if (!iso.ok()) return "";
  auto bytes = EncodeTet(iso->mesh);
  return bytes.ok() ? *bytes : "";
}

TEST(TetCodec, EveryTruncatedPrefixIsRefused) {
  const std::string bytes = SmallFile();
  ASSERT_FALSE(bytes.empty());
  for (size_t n = 0; n < bytes.size(); ++n) {
    auto back = DecodeTet(std::string_view(bytes).substr(0, n));
    ASSERT_FALSE(back.ok()) << n;
    ASSERT_EQ(back.status().code(), absl::StatusCode::kDataLoss) << n;
  }
}

TEST(TetCodec, DamagedBytesNeverCrash) {
  const std::string bytes = SmallFile();
  ASSERT_FALSE(bytes.empty());
  std::mt19937_64 rng(5);
  int refused = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string damaged = bytes;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) damaged[rng() % damaged.size()] ^= static_cast<char>(1 + rng() % 255);
    auto back = DecodeTet(damaged);
    if (!back.ok()) {
      EXPECT_EQ(back.status().code(), absl::StatusCode::kDataLoss);
      ++refused;
    } else {
      EXPECT_OK(ValidateMesh(*back));  // what decodes is a valid mesh
    }
  }
  EXPECT_GT(refused, 2000);  // zlib's checksum catches nearly all damage to the stream
}

TEST(TetCodec, WrittenFilesSliceLikeTheOriginal) {
  const absl::StatusOr<Mesh<4>> spheres = SpheresTets(false);
  ASSERT_OK(spheres);
  const Mesh<4>& m = *spheres;
  const std::string path = testing::TempDir() + "/spheres.tet";
  ASSERT_OK(WriteMesh(m, path));
  auto bytes = ReadFileBytes(path);
  ASSERT_TRUE(bytes.ok());
  auto back = DecodeTet(*bytes);
  ASSERT_TRUE(back.ok()) << back.status();
  // Time 14 is frame 2 (origin 10, spacing 2); frames are exact in the file.
  auto a = SliceAtTime(m, 14.0);
  auto b = SliceAtTime(*back, 14.0);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->simplices, b->simplices);
  EXPECT_EQ(AnalyzeMesh(*a), AnalyzeMesh(*b));
  EXPECT_EQ(WriteMesh(m, testing::TempDir() + "/spheres.xyz").code(), absl::StatusCode::kInvalidArgument);
}

// docs/tet-format.md is enough to read a file: a reader written from it in
// Python (struct, zlib) gets the same counts, indices and positions.
TEST(TetCodec, TheDocumentedLayoutReadsInPython) {
  const absl::StatusOr<Mesh<4>> spheres = SpheresTets(false);
  ASSERT_OK(spheres);
  const Mesh<4>& m = *spheres;
  const std::string dir = testing::TempDir();
  ASSERT_OK(WriteMesh(m, dir + "/m.tet", {}, {.position_bits = 12}));
  testing::WriteFile(dir + "/read.py", R"(import struct, sys, zlib
buf = open(sys.argv[1], 'rb').read()
h = struct.unpack_from('<8sIIQQ4q4d4d4d4iQQ', buf)
magic, version, bits, V, T = h[0:5]
lo, e, raw, deflated = h[17:21], h[21:25], h[25], h[26]
assert magic == b'ARISOTET' and version == 1 and len(buf) == 192 + deflated
data = zlib.decompress(buf[192:])
assert len(data) == raw
pos = 0
def varint():
    global pos
    v = shift = 0
    while True:
        b = data[pos]; pos += 1
        v |= (b & 0x7F) << shift; shift += 7
        if b < 0x80: return v
def signed():
    v = varint()
    return (v >> 1) ^ -(v & 1)
q = [0, 0, 0, 0]; points = []
for _ in range(V):
    for a in range(4): q[a] += signed()
    points.append([lo[a] + q[a] * 2.0 ** e[a] for a in range(4)])
first = 0; index_sum = 0
for _ in range(T):
    first += signed(); t = [first] + [first + signed() for _ in range(3)]
    index_sum += sum(t)
assert pos == len(data)
print(V, T, index_sum, '%.3f' % sum(p[0] + p[1] + p[2] + p[3] for p in points))
)");
  const testing::CommandResult r = testing::Run("python3 " + dir + "/read.py " + dir + "/m.tet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto back = DecodeTet(testing::ReadFile(dir + "/m.tet"));
  ASSERT_TRUE(back.ok());
  uint64_t index_sum = 0;
  for (const auto& t : m.simplices) index_sum += uint64_t{t[0]} + t[1] + t[2] + t[3];
  double coordinate_sum = 0;
  for (const auto& p : back->positions) coordinate_sum += static_cast<double>(p[0]) + p[1] + p[2] + p[3];
  char expected[128];
  std::snprintf(expected, sizeof expected, "%zu %zu %llu %.3f\n", m.positions.size(), m.simplices.size(),
                static_cast<unsigned long long>(index_sum), coordinate_sum);
  EXPECT_EQ(r.out, expected);
}

}  // namespace
}  // namespace ariso
