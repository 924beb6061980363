// Meshes written part by part (mesh_parts.h): for every format it writes,
// the bytes WriteMesh writes of the whole mesh, whatever the parts; bad
// parts refused without losing the others; the spool always removed.
#include "ariso/meshes/mesh_parts.h"

#include <filesystem>
#include <random>

#include <gtest/gtest.h>

#include "ariso/base/status_macros.h"
#include "ariso/meshes/mesh_io.h"
#include "ariso/meshes/tet_codec.h"
#include "ariso/volumes/file_bytes.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::TempDir;

// A random mesh whose simplices refer only to vertices before the end of
// their part, as welded bricks do; `cuts` receives where parts end (by
// simplex, and by vertex).
template <int D>
Mesh<D> RandomMesh(std::mt19937& rng, size_t simplices, bool normals, std::vector<std::array<size_t, 2>>& cuts) {
  Mesh<D> m;
  for (int a = 0; a < D; ++a) {
    m.grid_dims[a] = 17 + a;
    m.spacing[a] = 0.5 + 0.25 * a;
    m.origin[a] = -2.0 + a;
  }
  std::uniform_real_distribution<float> coordinate(0.0f, 16.0f);
  std::uniform_int_distribution<int> part_size(0, 3000);
  while (m.simplices.size() < simplices) {
    const int new_vertices = part_size(rng) / 4;  // a part may bring no vertex, or no simplex
    for (int v = 0; v < new_vertices; ++v) {
      Point<D> p, n{};
      for (int a = 0; a < D; ++a) p[a] = coordinate(rng);
      n[0] = 1.0f;
      m.positions.push_back(p);
      if (normals) m.normals.push_back(n);
    }
    const int new_simplices = m.positions.empty() ? 0 : part_size(rng);
    std::uniform_int_distribution<uint32_t> vertex(0, static_cast<uint32_t>(m.positions.size()) - 1);
    for (int s = 0; s < new_simplices && m.simplices.size() < simplices; ++s) {
      Simplex<D> t;
      for (uint32_t& v : t) v = vertex(rng);
      m.simplices.push_back(t);
    }
    cuts.push_back({m.simplices.size(), m.positions.size()});
  }
  return m;
}

// Part k of `m` as the writer takes it.
template <int D>
Mesh<D> Part(const Mesh<D>& m, const std::vector<std::array<size_t, 2>>& cuts, size_t k) {
  const std::array<size_t, 2> from = k == 0 ? std::array<size_t, 2>{0, 0} : cuts[k - 1];
  Mesh<D> part;
  part.simplices.assign(m.simplices.begin() + from[0], m.simplices.begin() + cuts[k][0]);
  part.positions.assign(m.positions.begin() + from[1], m.positions.begin() + cuts[k][1]);
  if (!m.normals.empty()) part.normals.assign(m.normals.begin() + from[1], m.normals.begin() + cuts[k][1]);
  return part;
}

std::string Bytes(const std::string& path) {
  auto bytes = ReadFileBytes(path);
  EXPECT_TRUE(bytes.ok()) << bytes.status();
  return bytes.ok() ? *bytes : std::string();
}

bool SpoolGone(const std::string& path) {
  for (const char* what : {"positions", "normals", "simplices"}) {
    if (std::filesystem::exists(path + "." + what + ".spool")) return false;
  }
  return true;
}

template <int D>
void ExpectSameBytesAsWhole(const std::vector<std::string>& extensions) {
  std::mt19937 rng(D);
  const std::string dir = TempDir();
  for (const bool normals : {false, true}) {
    for (const bool world : {true, false}) {
      // Large enough that the spool is read back in several runs.
      std::vector<std::array<size_t, 2>> cuts;
      const Mesh<D> whole = RandomMesh<D>(rng, 150000, normals, cuts);
      ASSERT_OK(ValidateMesh(whole));
      const MeshWriteOptions options{.world = world};
      for (const std::string& ext : extensions) {
        SCOPED_TRACE(::testing::Message() << ext << (normals ? " with normals" : "") << (world ? ", world" : ""));
        const std::string held = dir + "/held" + ext, parted = dir + "/parts" + ext;
        ASSERT_OK(WriteMesh(whole, held, options));
        auto writer = MeshPartsWriter<D>::Open(parted, whole, options);
        ASSERT_OK(writer.status());
        for (size_t k = 0; k < cuts.size(); ++k) ASSERT_OK((*writer)->Add(Part(whole, cuts, k)));
        EXPECT_EQ((*writer)->vertices(), whole.positions.size());
        EXPECT_EQ((*writer)->simplices(), whole.simplices.size());
        EXPECT_FALSE(SpoolGone(parted));
        ASSERT_OK((*writer)->Close());
        EXPECT_TRUE(SpoolGone(parted));
        const std::string bytes = Bytes(parted);
        EXPECT_GT(bytes.size(), whole.simplices.size() * 4);
        EXPECT_TRUE(bytes == Bytes(held)) << "the parts' file differs from the whole mesh's";
      }
    }
  }
}

TEST(MeshParts, TrianglesInPartsWriteTheBytesOfTheWholeMesh) { ExpectSameBytesAsWhole<3>({".ply", ".obj", ".vtk"}); }

TEST(MeshParts, TetrahedraInPartsWriteTheBytesOfTheWholeMesh) { ExpectSameBytesAsWhole<4>({".vtk", ".tet"}); }

TEST(MeshParts, TheTetFileIsTheEncodingInMemoryAndDecodesBack) {
  // The file is deflated a buffer at a time, EncodeTet's string at once.
  std::mt19937 rng(11);
  std::vector<std::array<size_t, 2>> cuts;
  const Mesh<4> whole = RandomMesh<4>(rng, 400000, false, cuts);
  const std::string path = TempDir() + "/whole.tet";
  ASSERT_OK(WriteMesh(whole, path));
  auto encoded = EncodeTet(whole);
  ASSERT_OK(encoded.status());
  EXPECT_GT(encoded->size(), size_t{1} << 20);
  EXPECT_TRUE(Bytes(path) == *encoded);
  auto back = DecodeTet(*encoded);
  ASSERT_OK(back.status());
  EXPECT_EQ(back->simplices, whole.simplices);
}

TEST(MeshParts, ABadPartIsRefusedAndTheOthersAreKept) {
  std::mt19937 rng(5);
  std::vector<std::array<size_t, 2>> cuts;
  const Mesh<3> whole = RandomMesh<3>(rng, 20000, true, cuts);
  const std::string dir = TempDir();
  auto writer = MeshPartsWriter<3>::Open(dir + "/bad.ply", whole);
  ASSERT_OK(writer.status());
  const auto expect_refused = [&](Mesh<3> bad, const char* why) {
    const absl::Status s = (*writer)->Add(bad);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << why << ": " << s;
  };
  for (size_t k = 0; k < cuts.size(); ++k) {
    const Mesh<3> part = Part(whole, cuts, k);
    if (k == 1) {
      Mesh<3> bad = part;
      bad.simplices.push_back({0, 1, static_cast<uint32_t>(whole.positions.size() + 5)});
      expect_refused(bad, "an index beyond the vertices");
      bad = part;
      bad.positions.push_back({0, std::nanf(""), 0});
      bad.normals.push_back({1, 0, 0});
      expect_refused(bad, "a NaN position");
      bad = part;
      bad.positions.push_back({0, 0, 0});
      expect_refused(bad, "a position without its normal");
      bad = part;
      bad.normals.clear();
      if (!bad.positions.empty()) expect_refused(bad, "a part without normals after parts with them");
    }
    ASSERT_OK((*writer)->Add(part));
  }
  ASSERT_OK((*writer)->Close());
  ASSERT_OK(WriteMesh(whole, dir + "/good.ply"));
  EXPECT_TRUE(Bytes(dir + "/bad.ply") == Bytes(dir + "/good.ply"));
  EXPECT_EQ((*writer)->Close().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(MeshParts, RefusesWholeMeshFormatsAndCleansUpWhenNotClosed) {
  const Mesh<3> frame;
  const std::string dir = TempDir();
  for (const char* path : {"/m.drc", "/m.glb", "/m.tet", "/m.stl"}) {
    auto writer = MeshPartsWriter<3>::Open(dir + path, frame);
    EXPECT_EQ(writer.status().code(), absl::StatusCode::kInvalidArgument) << path;
    EXPECT_TRUE(SpoolGone(dir + path));
  }
  EXPECT_EQ(MeshPartsWriter<4>::Open(dir + "/m.ply", Mesh<4>{}).status().code(), absl::StatusCode::kInvalidArgument);
  // No folder to write in: the error names the path.
  auto nowhere = MeshPartsWriter<3>::Open(dir + "/no/such/folder/m.ply", frame);
  ASSERT_FALSE(nowhere.ok());
  EXPECT_NE(nowhere.status().message().find("no/such/folder"), std::string::npos) << nowhere.status();
  {
    auto writer = MeshPartsWriter<3>::Open(dir + "/dropped.ply", frame);
    ASSERT_OK(writer.status());
    Mesh<3> part;
    part.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    part.simplices = {{0, 1, 2}};
    ASSERT_OK((*writer)->Add(part));
    EXPECT_FALSE(SpoolGone(dir + "/dropped.ply"));
  }  // dropped without Close: the spool goes, and no file is written
  EXPECT_TRUE(SpoolGone(dir + "/dropped.ply"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/dropped.ply"));
}

}  // namespace
}  // namespace ariso
