#include "ariso/meshes/draco_codec.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "ariso/analysis/mesh_check.h"
#include "ariso/meshes/mesh_io.h"
#include "ariso/volumes/file_bytes.h"
#include "mesh_fixtures.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::TempDir;

Mesh<3> ScaledTorus(int n) {
  Mesh<3> m = testing::TorusMesh(n);
  m.spacing = {0.5, 2.0, 1.0};
  m.origin = {10.0, -1.0, 3.0};
  return m;
}

float Distance(const Point<3>& a, const Point<3>& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

// Largest quantization error of `bits` over the bounding box of `points`:
// a power-of-two step below 2 extent / (2^bits - 3), aligned with the grid;
// half a step per axis, with a little slack.
float QuantizationError(const std::vector<Point<3>>& points, int bits) {
  float extent = 0;
  for (int a = 0; a < 3; ++a) {
    const auto [lo, hi] = std::minmax_element(points.begin(), points.end(),
                                              [a](const Point<3>& p, const Point<3>& q) { return p[a] < q[a]; });
    extent = std::max(extent, (*hi)[a] - (*lo)[a]);
  }
  return 1.01f * std::sqrt(3.0f) * extent / static_cast<float>((1 << bits) - 3) + 1e-6f;
}

// For each decoded point, the index of the nearest expected point.
std::vector<uint32_t> MatchPoints(const std::vector<Point<3>>& decoded, const std::vector<Point<3>>& expected) {
  std::vector<uint32_t> match;
  for (const auto& p : decoded) {
    uint32_t best = 0;
    for (uint32_t i = 1; i < expected.size(); ++i) {
      if (Distance(p, expected[i]) < Distance(p, expected[best])) best = i;
    }
    match.push_back(best);
  }
  return match;
}

// Triangles as a set, each rotated to start at its smallest index (keeps
// orientation).
std::multiset<Simplex<3>> Canonical(const std::vector<Simplex<3>>& tris) {
  std::multiset<Simplex<3>> out;
  for (Simplex<3> t : tris) {
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    out.insert(t);
  }
  return out;
}

// Checks that `decoded` is `want` up to point order and quantization: same
// counts, every point within `tolerance` of its match, the matching is a
// bijection, and the triangles (with orientation) map onto the original ones.
void ExpectSameMesh(const Mesh<3>& decoded, const std::vector<Point<3>>& want_positions,
                    const std::vector<Simplex<3>>& want_tris, float tolerance) {
  ASSERT_EQ(decoded.positions.size(), want_positions.size());
  ASSERT_EQ(decoded.simplices.size(), want_tris.size());
  const std::vector<uint32_t> match = MatchPoints(decoded.positions, want_positions);
  float worst = 0;
  for (size_t i = 0; i < match.size(); ++i)
    worst = std::max(worst, Distance(decoded.positions[i], want_positions[match[i]]));
  EXPECT_LE(worst, tolerance);
  EXPECT_EQ(std::set<uint32_t>(match.begin(), match.end()).size(), match.size()) << "two points matched one";
  std::vector<Simplex<3>> mapped = decoded.simplices;
  for (auto& t : mapped) {
    for (uint32_t& v : t) v = match[v];
  }
  EXPECT_EQ(Canonical(mapped), Canonical(want_tris));
}

std::vector<Point<3>> WorldPositions(const Mesh<3>& m) {
  std::vector<Point<3>> w;
  for (const auto& p : m.positions) w.push_back(ToWorld(m, p));
  return w;
}

TEST(Draco, ValidatesOptions) {
  const Mesh<3> m = testing::TetrahedronSurface();
  for (DracoOptions bad :
       {DracoOptions{.position_bits = 0}, DracoOptions{.position_bits = 31}, DracoOptions{.normal_bits = 0},
        DracoOptions{.normal_bits = 31}, DracoOptions{.speed = -1}, DracoOptions{.speed = 11}}) {
    const auto r = EncodeDraco(m, bad);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("Draco option"), absl::string_view::npos) << r.status();
  }
  for (DracoOptions ok : {DracoOptions{.position_bits = 1, .speed = 0}, DracoOptions{.position_bits = 30, .speed = 10},
                          DracoOptions{.normal_bits = 30, .normals = true}}) {
    EXPECT_OK(EncodeDraco(m, ok));
  }
}

TEST(Draco, RoundTripKeepsCountsGeometryAndOrientation) {
  const Mesh<3> m = ScaledTorus(12);
  const std::vector<Point<3>> world = WorldPositions(m);
  for (int speed : {0, 5, 10}) {
    for (int bits : {11, 14, 20, 26}) {
      SCOPED_TRACE(::testing::Message() << "speed " << speed << " bits " << bits);
      auto bytes = EncodeDraco(m, {.position_bits = bits, .speed = speed});
      ASSERT_OK(bytes);
      EXPECT_EQ(bytes->rfind("DRACO", 0), 0u);
      auto back = DecodeDraco(*bytes);
      ASSERT_OK(back);
      EXPECT_TRUE(back->normals.empty());
      ExpectSameMesh(*back, world, m.simplices, QuantizationError(world, bits));
      const MeshTopology t = AnalyzeMesh(*back);
      EXPECT_EQ(t.euler, 0);
      EXPECT_TRUE(t.IsClosedManifold()) << ToString(t);
    }
  }
}

TEST(Draco, IndexUnitsAndNormals) {
  const Mesh<3> m = ScaledTorus(10);
  auto bytes = EncodeDraco(m, {.normal_bits = 12, .normals = true}, /*world=*/false);
  ASSERT_OK(bytes);
  auto back = DecodeDraco(*bytes);
  ASSERT_OK(back);
  ExpectSameMesh(*back, m.positions, m.simplices, QuantizationError(m.positions, 14));
  ASSERT_EQ(back->normals.size(), m.positions.size());
  const std::vector<uint32_t> match = MatchPoints(back->positions, m.positions);
  float worst = 0;
  for (size_t i = 0; i < match.size(); ++i) worst = std::max(worst, Distance(back->normals[i], m.normals[match[i]]));
  EXPECT_LT(worst, 2e-3f);  // 12-bit octahedral: ~1e-3 rad
  // World normals follow the spacing.
  bytes = EncodeDraco(m, {.normals = true});
  ASSERT_OK(bytes);
  back = DecodeDraco(*bytes);
  ASSERT_OK(back);
  const std::vector<uint32_t> wmatch = MatchPoints(back->positions, WorldPositions(m));
  for (size_t i = 0; i < wmatch.size(); ++i) {
    EXPECT_LT(Distance(back->normals[i], NormalToWorld(m, m.normals[wmatch[i]])), 1e-2f);
  }
  // Normals are left out unless asked for.
  bytes = EncodeDraco(m, {});
  ASSERT_OK(bytes);
  EXPECT_TRUE(DecodeDraco(*bytes)->normals.empty());
}

TEST(Draco, EmptyMeshIsTheEmptyString) {
  auto bytes = EncodeDraco(Mesh<3>{}, {});
  ASSERT_OK(bytes);
  EXPECT_TRUE(bytes->empty());
  auto back = DecodeDraco("");
  ASSERT_OK(back);
  EXPECT_TRUE(back->positions.empty() && back->simplices.empty());
  const std::string path = TempDir() + "/empty.drc";
  ASSERT_OK(WriteDraco(Mesh<3>{}, path, {}));
  EXPECT_TRUE(testing::ReadFile(path).empty());
}

TEST(Draco, DegenerateTriangles) {
  Mesh<3> m = testing::TetrahedronSurface();
  m.simplices.push_back({1, 1, 2});
  // Edgebreaker (speed < 10) drops the degenerate triangle; the sequential
  // coder (speed 10) keeps it.
  for (int speed : {5, 10}) {
    auto bytes = EncodeDraco(m, {.speed = speed});
    ASSERT_OK(bytes);
    auto back = DecodeDraco(*bytes);
    ASSERT_OK(back);
    EXPECT_EQ(back->simplices.size(), speed == 10 ? 5u : 4u) << "speed " << speed;
  }
  Mesh<3> all_degenerate = m;
  all_degenerate.simplices = {{0, 0, 1}};
  EXPECT_EQ(EncodeDraco(all_degenerate, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(Draco, RejectsInconsistentMeshes) {
  Mesh<3> m = testing::TetrahedronSurface();
  m.simplices[0][0] = 4;
  EXPECT_EQ(EncodeDraco(m, {}).status().code(), absl::StatusCode::kInvalidArgument);
  m = testing::TetrahedronSurface();
  m.positions[0][0] = std::nanf("");
  EXPECT_EQ(EncodeDraco(m, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(Draco, BadBytesGiveErrors) {
  for (const std::string& bad : {std::string("x"), std::string("hello world, not draco"), std::string("DRACO"),
                                 std::string("DRACO\x02\x02\x01\x01\x00\x00", 11), std::string(1000, '\0')}) {
    const auto r = DecodeDraco(bad);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument) << r.status();
  }
}

// A varint as Draco writes it (7 bits a byte, low first).
std::string Varint(uint64_t v) {
  std::string s;
  do {
    s += static_cast<char>((v & 0x7f) | (v > 0x7f ? 0x80 : 0));
    v >>= 7;
  } while (v != 0);
  return s;
}

// A stream whose header claims more faces than its bytes can hold is
// refused before Draco sizes its tables by the claim (fuzz_draco found 3 KB
// asking for 10 GB); so are the bitstreams whose header ariso does not read.
TEST(Draco, CountsBeyondTheStreamAreRefusedBeforeDecoding) {
  for (int speed : {5, 10}) {  // Edgebreaker, sequential
    auto bytes = EncodeDraco(ScaledTorus(8), {.speed = speed});
    ASSERT_OK(bytes);
    ASSERT_OK(DecodeDraco(*bytes));
    // Header (11 bytes), Edgebreaker's traversal type, then the counts.
    const size_t counts = speed == 10 ? 11 : 12;
    const std::string head = bytes->substr(0, counts), tail(3000, '\x01');
    const std::string huge = speed == 10 ? head + Varint(320'000'000) + Varint(1000) + tail
                                         : head + Varint(1000) + Varint(320'000'000) + tail;
    const auto r = DecodeDraco(huge);
    EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("claims 320000000 faces"), std::string::npos) << r.status();
    std::string old = *bytes;
    old[6] = 1;  // bitstream 2.1
    EXPECT_NE(DecodeDraco(old).status().message().find("ariso reads 2.2"), std::string_view::npos);
    std::string metadata = *bytes;
    metadata[10] = static_cast<char>(metadata[10] | 0x80);  // flags (little-endian u16): METADATA_FLAG_MASK
    EXPECT_NE(DecodeDraco(metadata).status().message().find("with metadata"), std::string_view::npos);
  }
}

TEST(Draco, TruncatedStreamsNeverCrash) {
  for (int speed : {0, 10}) {
    auto bytes = EncodeDraco(ScaledTorus(8), {.speed = speed, .normals = true});
    ASSERT_OK(bytes);
    int decoded = 0;
    for (size_t n = 0; n < bytes->size(); ++n) {
      const auto r = DecodeDraco(std::string_view(*bytes).substr(0, n));
      if (!r.ok()) continue;
      ++decoded;
      for (const Simplex<3>& t : r->simplices) {
        for (uint32_t v : t) ASSERT_LT(v, r->positions.size());
      }
    }
    EXPECT_LE(decoded, 1) << "only the empty prefix should decode";  // n = 0: the empty mesh
  }
}

TEST(Draco, CorruptedStreamsNeverCrash) {
  auto bytes = EncodeDraco(ScaledTorus(8), {.normals = true});
  ASSERT_OK(bytes);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    std::string corrupt = *bytes;
    std::uniform_int_distribution<size_t> at(0, corrupt.size() - 1);
    for (int k = 0; k < 1 + trial % 3; ++k) corrupt[at(rng)] = static_cast<char>(rng());
    const auto r = DecodeDraco(corrupt);
    if (!r.ok()) continue;
    for (const Simplex<3>& t : r->simplices) {
      for (uint32_t v : t) ASSERT_LT(v, r->positions.size());
    }
  }
}

TEST(Draco, DebianDracoDecoderReadsOurFiles) {
  ASSERT_EQ(testing::Run("command -v draco_decoder").exit_code, 0)
      << "draco_decoder missing: deploy/install-deps.sh installs Debian's draco package";
  const Mesh<3> m = ScaledTorus(12);
  const std::string dir = TempDir();
  ASSERT_OK(WriteDraco(m, dir + "/t.drc", {.position_bits = 16, .speed = 7}));
  const auto r = testing::Run("draco_decoder -i " + dir + "/t.drc -o " + dir + "/t.ply");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  auto ply = ReadPly(dir + "/t.ply");
  ASSERT_OK(ply);
  const std::vector<Point<3>> world = WorldPositions(m);
  ExpectSameMesh(*ply, world, m.simplices, QuantizationError(world, 16));
}

TEST(Draco, DebianDracoEncoderReadsOurPlyAndObj) {
  ASSERT_EQ(testing::Run("command -v draco_encoder").exit_code, 0)
      << "draco_encoder missing: deploy/install-deps.sh installs Debian's draco package";
  const Mesh<3> m = ScaledTorus(12);
  const std::vector<Point<3>> world = WorldPositions(m);
  const std::string dir = TempDir();
  for (const std::string ext : {".ply", ".obj"}) {
    ASSERT_OK(WriteMesh(m, dir + "/t" + ext));
    const auto r = testing::Run("draco_encoder -qp 16 -i " + dir + "/t" + ext + " -o " + dir + "/t.drc");
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    auto back = DecodeDraco(testing::ReadFile(dir + "/t.drc"));
    ASSERT_OK(back);
    ExpectSameMesh(*back, world, m.simplices, QuantizationError(world, 16));
    EXPECT_EQ(back->normals.size(), m.positions.size()) << ext;
  }
}

// Two points closer than a quantization step (as marching-cubes vertices
// near a sample are) get two lattice points, and the mesh that comes back
// has as many distinct positions as it had points.
TEST(Draco, QuantizationKeepsPointsApart) {
  Mesh<3> m;
  m.positions = {{0, 0, 0}, {0.001f, 0, 0}, {0, 0.001f, 0}, {64, 0, 0}, {0, 64, 0}, {0, 0, 64}};
  m.simplices = {{0, 3, 4}, {1, 4, 5}, {2, 5, 3}, {0, 1, 2}};
  DracoReport report;
  auto bytes = EncodeDraco(m, {.position_bits = 10, .speed = 10}, true, &report);
  ASSERT_OK(bytes);
  EXPECT_EQ(report.separated, 2);
  EXPECT_EQ(report.shared, 0);
  auto back = DecodeDraco(*bytes);
  ASSERT_OK(back);
  std::set<Point<3>> distinct(back->positions.begin(), back->positions.end());
  EXPECT_EQ(distinct.size(), m.positions.size());
  // A step is 1/8 here (64 in 2^10 - 3 steps, rounded up to a power of two):
  // the moved points stay within 2.5 steps.
  for (const Point<3>& p : back->positions) {
    float nearest = 1e9f;
    for (const Point<3>& q : m.positions) nearest = std::min(nearest, Distance(p, q));
    EXPECT_LE(nearest, 2.5f * 0.125f * std::sqrt(3.0f));
  }
  // More points in one place than there are lattice points near it: the
  // rest share and are counted.
  Mesh<3> crowd;
  for (int i = 0; i < 200; ++i) crowd.positions.push_back({0.001f * static_cast<float>(i), 0, 0});
  crowd.positions.push_back({64, 64, 64});
  for (uint32_t i = 0; i + 1 < 200; ++i) crowd.simplices.push_back({i, i + 1, 200});
  ASSERT_OK(EncodeDraco(crowd, {.position_bits = 10, .speed = 10}, true, &report));
  EXPECT_EQ(report.separated + report.shared, 199);
  EXPECT_GT(report.shared, 0);
}

// A mesh in parts decodes, welded, to exactly the single stream's points,
// triangles and normals, and is as closed as the input; every part is a
// Draco mesh of its own.
TEST(Draco, PartsWeldBackToTheSingleStream) {
  struct Case {
    int n, parts, speed, bits;
    bool world, normals;
  };
  for (const Case c :
       {Case{130, 2, 5, 14, true, false}, Case{130, 16, 7, 11, false, true}, Case{200, 4, 0, 14, true, true},
        Case{200, 16, 10, 20, true, false}, Case{150, 3, 5, 8, false, false}}) {
    SCOPED_TRACE(::testing::Message() << "torus " << c.n << ", " << c.parts << " parts, speed " << c.speed);
    const Mesh<3> m = ScaledTorus(c.n);
    const DracoOptions o{.position_bits = c.bits, .speed = c.speed, .normals = c.normals, .parts = c.parts};
    auto single = EncodeDraco(m, o, c.world);
    auto split = EncodeDracoParts(m, o, c.world);
    ASSERT_OK(single);
    ASSERT_OK(split);
    const size_t want = std::min<size_t>(c.parts, m.simplices.size() / kMinPartTriangles);
    ASSERT_EQ(split->part_bytes.size(), want);
    ASSERT_GT(want, 1u);
    uint64_t sum = 0, triangles = 0;
    for (const uint64_t b : split->part_bytes) {
      auto part = DecodeDraco(std::string_view(split->bytes).substr(sum, b));
      ASSERT_OK(part);
      EXPECT_GT(part->simplices.size(), 0u);
      triangles += part->simplices.size();
      sum += b;
    }
    EXPECT_EQ(sum, split->bytes.size());
    EXPECT_EQ(triangles, m.simplices.size());
    auto a = DecodeDraco(*single);
    auto b = DecodeDracoParts(split->bytes, split->part_bytes);
    ASSERT_OK(a);
    ASSERT_OK(b);
    ASSERT_EQ(b->positions.size(), a->positions.size());
    EXPECT_EQ(std::set<Point<3>>(b->positions.begin(), b->positions.end()),
              std::set<Point<3>>(a->positions.begin(), a->positions.end()));
    EXPECT_EQ(testing::TrianglesByPosition(*b), testing::TrianglesByPosition(*a));
    if (c.normals) {
      std::map<Point<3>, Point<3>> normal;
      for (size_t i = 0; i < a->positions.size(); ++i) normal[a->positions[i]] = a->normals[i];
      ASSERT_EQ(b->normals.size(), b->positions.size());
      for (size_t i = 0; i < b->positions.size(); ++i) EXPECT_EQ(b->normals[i], normal[b->positions[i]]);
    }
    const MeshTopology t = AnalyzeMesh(*b);
    EXPECT_EQ(t.components, 1);
    EXPECT_EQ(t.euler, 0);
    EXPECT_EQ(t.boundary_faces + t.border_boundary_faces, 0);
    EXPECT_EQ(t.nonmanifold_faces, 0);
    EXPECT_TRUE(t.orientation_consistent);
  }
}

TEST(Draco, SmallMeshesAndCoarseQuantizationStayOneStream) {
  const DracoOptions o{.parts = 8};
  auto small = EncodeDracoParts(ScaledTorus(40), o);  // 3,200 triangles
  ASSERT_OK(small);
  EXPECT_EQ(small->part_bytes.size(), 1u);
  auto coarse = EncodeDracoParts(ScaledTorus(200), {.position_bits = 3, .parts = 8});  // no aligned lattice
  ASSERT_OK(coarse);
  EXPECT_EQ(coarse->part_bytes.size(), 1u);
  auto empty = EncodeDracoParts(Mesh<3>{}, o);
  ASSERT_OK(empty);
  EXPECT_TRUE(empty->part_bytes.empty());
  EXPECT_EQ(EncodeDracoParts(ScaledTorus(8), {.parts = 0}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(EncodeDracoParts(ScaledTorus(8), {.parts = kMaxDracoParts + 1}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(Draco, PartSizesThatDoNotAddUpAreRefused) {
  auto split = EncodeDracoParts(ScaledTorus(130), {.parts = 2});
  ASSERT_OK(split);
  ASSERT_EQ(split->part_bytes.size(), 2u);
  const uint64_t a = split->part_bytes[0], b = split->part_bytes[1];
  for (const std::vector<uint64_t>& bad :
       {std::vector<uint64_t>{a, b - 1}, std::vector<uint64_t>{a, b + 1}, std::vector<uint64_t>{0, a + b},
        std::vector<uint64_t>{a + b, 0}, std::vector<uint64_t>{a - 1, b + 1}, std::vector<uint64_t>{a, b, 1}}) {
    EXPECT_EQ(DecodeDracoParts(split->bytes, bad).status().code(), absl::StatusCode::kInvalidArgument)
        << bad[0] << " " << bad[1];
  }
}

TEST(Draco, DebianDracoDecoderReadsEveryPart) {
  ASSERT_EQ(testing::Run("command -v draco_decoder").exit_code, 0)
      << "draco_decoder missing: deploy/install-deps.sh installs Debian's draco package";
  const Mesh<3> m = ScaledTorus(200);
  auto split = EncodeDracoParts(m, {.parts = 4});
  ASSERT_OK(split);
  ASSERT_EQ(split->part_bytes.size(), 4u);
  const std::string dir = TempDir();
  uint64_t at = 0;
  size_t triangles = 0;
  for (size_t k = 0; k < split->part_bytes.size(); at += split->part_bytes[k++]) {
    const std::string drc = absl::StrCat(dir, "/p", k, ".drc"), ply = absl::StrCat(dir, "/p", k, ".ply");
    ASSERT_OK(WriteFileBytes(drc, split->bytes.substr(at, split->part_bytes[k])));
    const auto r = testing::Run("draco_decoder -i " + drc + " -o " + ply);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    auto part = ReadPly(ply);
    ASSERT_OK(part);
    triangles += part->simplices.size();
  }
  EXPECT_EQ(triangles, m.simplices.size());
}

TEST(Draco, WriteErrorsNameThePath) {
  const std::string path = TempDir() + "/missing/dir/x.drc";
  const absl::Status s = WriteDraco(testing::TetrahedronSurface(), path, {});
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find(path), absl::string_view::npos) << s;
}

}  // namespace
}  // namespace ariso
