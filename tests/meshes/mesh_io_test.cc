#include "ariso/meshes/mesh_io.h"

#include <bit>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include "mesh_fixtures.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::ReadFile;
using testing::TempDir;
using testing::WriteFile;

// The torus with a non-trivial index-to-world map.
Mesh<3> Scaled(Mesh<3> m) {
  m.spacing = {0.5, 2.0, 1.25};
  m.origin = {10.0, -1.0, 3.0};
  return m;
}

std::vector<Point<3>> WorldPositions(const Mesh<3>& m) {
  std::vector<Point<3>> w;
  for (const auto& p : m.positions) w.push_back(ToWorld(m, p));
  return w;
}

std::vector<Point<3>> WorldNormals(const Mesh<3>& m) {
  std::vector<Point<3>> w;
  for (const auto& n : m.normals) w.push_back(NormalToWorld(m, n));
  return w;
}

TEST(MeshIo, WorldTransform) {
  Mesh<3> m = Scaled(testing::TetrahedronSurface());
  EXPECT_EQ(ToWorld(m, {2, 1, 4}), (Point<3>{11.0f, 1.0f, 8.0f}));
  // Normal (1, 1, 0) / spacing = (2, 0.5, 0), normalized.
  const Point<3> n = NormalToWorld(m, {1, 1, 0});
  const float len = std::sqrt(4.25f);
  EXPECT_NEAR(n[0], 2 / len, 1e-6);
  EXPECT_NEAR(n[1], 0.5 / len, 1e-6);
  EXPECT_EQ(n[2], 0.0f);
}

TEST(MeshIo, PlyRoundTripInWorldUnits) {
  const Mesh<3> m = Scaled(testing::TorusMesh(6));
  const std::string path = TempDir() + "/torus.ply";
  ASSERT_OK(WritePly(m, path));
  const std::string bytes = ReadFile(path);
  EXPECT_EQ(bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0), 0u);
  EXPECT_NE(bytes.find("element vertex 36\n"), std::string::npos);
  EXPECT_NE(bytes.find("property float nx\n"), std::string::npos);
  EXPECT_NE(bytes.find("element face 72\nproperty list uchar int vertex_indices\nend_header\n"), std::string::npos);
  auto back = ReadPly(path);
  ASSERT_OK(back);
  EXPECT_EQ(back->positions, WorldPositions(m));
  EXPECT_EQ(back->normals, WorldNormals(m));
  EXPECT_EQ(back->simplices, m.simplices);
}

TEST(MeshIo, PlyRoundTripInIndexUnitsWithoutNormals) {
  const Mesh<3> m = Scaled(testing::TorusMesh(5));
  const std::string path = TempDir() + "/torus.ply";
  ASSERT_OK(WritePly(m, path, {.world = false, .normals = false}));
  EXPECT_EQ(ReadFile(path).find("property float nx"), std::string::npos);
  auto back = ReadPly(path);
  ASSERT_OK(back);
  EXPECT_EQ(back->positions, m.positions);
  EXPECT_TRUE(back->normals.empty());
  EXPECT_EQ(back->simplices, m.simplices);
}

TEST(MeshIo, ObjRoundTrip) {
  const Mesh<3> m = Scaled(testing::TorusMesh(6));
  const std::string path = TempDir() + "/torus.obj";
  ASSERT_OK(WriteObj(m, path));
  const std::string text = ReadFile(path);
  EXPECT_NE(text.find("\nf 1//1 7//7 8//8\n"), std::string::npos) << text.substr(0, 200);
  auto back = ReadObj(path);
  ASSERT_OK(back);
  EXPECT_EQ(back->positions, WorldPositions(m));  // shortest round-trip float text
  EXPECT_EQ(back->normals, WorldNormals(m));
  EXPECT_EQ(back->simplices, m.simplices);

  ASSERT_OK(WriteObj(m, path, {.world = false, .normals = false}));
  EXPECT_EQ(ReadFile(path).find("vn"), std::string::npos);
  EXPECT_NE(ReadFile(path).find("\nf 1 7 8\n"), std::string::npos);
  back = ReadObj(path);
  ASSERT_OK(back);
  EXPECT_EQ(back->positions, m.positions);
  EXPECT_TRUE(back->normals.empty());
  EXPECT_EQ(back->simplices, m.simplices);
}

TEST(MeshIo, ReadObjVariants) {
  const std::string obj =
      "# comment\r\n"
      "o thing\nv 0 0 0\nv 1 0 0\nv +1 1 0\nv 0 1 0 1.0\n"
      "vt 0 0\nvn 0 0 1\n"
      "s off\nf 1/1/1 2/1/1 3/1/1 4/1/1\n"  // a quad with texture and normal indices
      "f -4 -2 -1\n";                       // relative indices
  auto m = ParseObj(obj);
  ASSERT_OK(m);
  EXPECT_EQ(m->positions.size(), 4u);
  EXPECT_EQ(m->simplices, (std::vector<Simplex<3>>{{0, 1, 2}, {0, 2, 3}, {0, 2, 3}}));
  EXPECT_TRUE(m->normals.empty());  // one vn for four v: not per-vertex normals
}

TEST(MeshIo, ReadObjErrors) {
  for (const std::string bad :
       {"v 1 2\n", "v 1 2 x\n", "v 1 2 nan\n", "v 0 0 0\nf 1 2 3\n", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
        "v 0 0 0\nf 0 1 1\n", "v 0 0 0\nf 1//7 1 1\n", "v 0 0 0\nf a b c\n"}) {
    const auto m = ParseObj(bad, "bad.obj");
    EXPECT_EQ(m.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(m.status().message().find("bad.obj"), absl::string_view::npos);
  }
}

// A little-endian PLY written by hand: ushort list counts, uint indices,
// double coordinates, an extra vertex property, an extra element, a quad.
std::string HandMadePly() {
  std::string s =
      "ply\nformat binary_little_endian 1.0\ncomment hand made\n"
      "element vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\n"
      "element face 1\nproperty list ushort uint vertex_index\nproperty float quality\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\n"
      "end_header\n";
  auto put = [&s](auto v) {
    static_assert(std::endian::native == std::endian::little);
    s.append(reinterpret_cast<const char*>(&v), sizeof(v));
  };
  const double xyz[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.5}};
  for (const auto& p : xyz) {
    for (double c : p) put(c);
    put(uint8_t{200});
  }
  put(uint16_t{4});
  for (uint32_t v : {0u, 1u, 2u, 3u}) put(v);
  put(1.5f);
  put(int32_t{0});
  put(int32_t{1});
  return s;
}

TEST(MeshIo, ReadPlyToleratesOtherLayouts) {
  auto m = ParsePly(HandMadePly());
  ASSERT_OK(m);
  EXPECT_EQ(m->positions, (std::vector<Point<3>>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.5f}}));
  EXPECT_EQ(m->simplices, (std::vector<Simplex<3>>{{0, 1, 2}, {0, 2, 3}}));
  EXPECT_TRUE(m->normals.empty());
}

TEST(MeshIo, ReadPlyRejectsBadFilesWithoutCrashing) {
  const std::string good = HandMadePly();
  // Every truncation of the body, and of the header.
  for (size_t n = 0; n < good.size(); ++n) {
    EXPECT_FALSE(ParsePly(good.substr(0, n)).ok()) << n;
  }
  std::string ascii = good;
  ascii.replace(ascii.find("binary_little_endian"), 20, "ascii");
  EXPECT_NE(ParsePly(ascii, "a.ply").status().message().find("binary_little_endian"), absl::string_view::npos);
  std::string big_count = good;
  big_count.replace(big_count.find("vertex 4"), 8, "vertex 999999999999");
  EXPECT_FALSE(ParsePly(big_count).ok());
  std::string bad_index = good;
  bad_index[bad_index.size() - 8 - 4 - 4] = 9;  // last corner of the quad: vertex 9 of 4
  EXPECT_NE(ParsePly(bad_index).status().message().find("vertex 9"), absl::string_view::npos);
  EXPECT_FALSE(ParsePly("not a ply\n").ok());
  EXPECT_FALSE(ParsePly("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nend_header\n1234")
                   .ok());  // no y, z
  auto missing = ReadPly(TempDir() + "/missing.ply");
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("missing.ply"), absl::string_view::npos);
}

TEST(MeshIo, UnwritablePathNamesThePath) {
  const Mesh<3> m = testing::TetrahedronSurface();
  const std::string path = TempDir() + "/no/such/dir/out";
  for (const std::string ext : {".ply", ".obj", ".vtk", ".drc"}) {
    const absl::Status s = WriteMesh(m, path + ext);
    EXPECT_FALSE(s.ok()) << ext;
    EXPECT_NE(s.message().find(path + ext), absl::string_view::npos) << s;
  }
  const absl::Status s4 = WriteMesh(testing::SimplexBoundary(), path + ".vtk");
  EXPECT_NE(s4.message().find(path), absl::string_view::npos) << s4;
}

TEST(MeshIo, WriteMeshDispatchesOnExtension) {
  const Mesh<3> m = testing::TorusMesh(4);
  const std::string dir = TempDir();
  ASSERT_OK(WriteMesh(m, dir + "/a.PLY"));
  EXPECT_EQ(ReadFile(dir + "/a.PLY").rfind("ply\n", 0), 0u);
  ASSERT_OK(WriteMesh(m, dir + "/a.obj"));
  EXPECT_EQ(ReadFile(dir + "/a.obj").rfind("# written by ariso\nv ", 0), 0u);
  ASSERT_OK(WriteMesh(m, dir + "/a.drc"));
  EXPECT_EQ(ReadFile(dir + "/a.drc").rfind("DRACO", 0), 0u);
  ASSERT_OK(WriteMesh(m, dir + "/a.vtk"));
  EXPECT_EQ(ReadFile(dir + "/a.vtk").rfind("# vtk DataFile Version 3.0\n", 0), 0u);
  const absl::Status stl = WriteMesh(m, dir + "/a.stl");
  EXPECT_EQ(stl.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(stl.message().find("'.stl'"), absl::string_view::npos) << stl;
  EXPECT_FALSE(WriteMesh(m, dir + "/noext").ok());
  const absl::Status ply4 = WriteMesh(testing::SimplexBoundary(), dir + "/b.ply");
  EXPECT_EQ(ply4.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(std::filesystem::exists(dir + "/b.ply"));
}

TEST(MeshIo, WritersRejectInconsistentMeshes) {
  const std::string dir = TempDir();
  Mesh<3> m = testing::TetrahedronSurface();
  m.simplices.push_back({0, 1, 4});
  EXPECT_EQ(WritePly(m, dir + "/x.ply").code(), absl::StatusCode::kInvalidArgument);
  m = testing::TetrahedronSurface();
  m.normals.resize(3);
  EXPECT_EQ(WriteObj(m, dir + "/x.obj").code(), absl::StatusCode::kInvalidArgument);
  m = testing::TetrahedronSurface();
  m.positions[2][1] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(WriteVtk(m, dir + "/x.vtk").code(), absl::StatusCode::kInvalidArgument);
  Mesh<4> t = testing::SimplexBoundary();
  t.simplices[0][3] = 5;
  EXPECT_EQ(WriteVtk(t, dir + "/y.vtk").code(), absl::StatusCode::kInvalidArgument);
}

// Minimal reader of the legacy VTK files we write: header lines and
// big-endian binary blocks.
class VtkParser {
 public:
  explicit VtkParser(std::string bytes) : bytes_(std::move(bytes)) {}
  std::string Line() {
    const size_t eol = bytes_.find('\n', pos_);
    if (eol == std::string::npos) return "<eof>";
    std::string line = bytes_.substr(pos_, eol - pos_);
    pos_ = eol + 1;
    return line;
  }
  template <class T>
  std::vector<T> Block(size_t count) {
    std::vector<T> out;
    for (size_t i = 0; i < count && pos_ + sizeof(T) <= bytes_.size(); ++i, pos_ += sizeof(T)) {
      uint32_t raw;
      std::memcpy(&raw, bytes_.data() + pos_, 4);
      out.push_back(std::bit_cast<T>(__builtin_bswap32(raw)));
    }
    EXPECT_EQ(Line(), "");  // the newline after the block
    return out;
  }
  bool AtEnd() const { return pos_ == bytes_.size(); }

 private:
  std::string bytes_;
  size_t pos_ = 0;
};

TEST(MeshIo, VtkTetrahedraInR4) {
  Mesh<4> m = testing::SimplexBoundary();
  m.spacing = {0.5, 1, 2, 0.25};
  m.origin = {1, 2, 3, 100};
  const std::string path = TempDir() + "/s.vtk";
  ASSERT_OK(WriteMesh(m, path));
  VtkParser vtk(ReadFile(path));
  EXPECT_EQ(vtk.Line(), "# vtk DataFile Version 3.0");
  EXPECT_NE(vtk.Line().find("ariso"), std::string::npos);
  EXPECT_EQ(vtk.Line(), "BINARY");
  EXPECT_EQ(vtk.Line(), "DATASET UNSTRUCTURED_GRID");
  EXPECT_EQ(vtk.Line(), "POINTS 5 float");
  const std::vector<float> xyz = vtk.Block<float>(15);
  // Vertex 1 is (2,1,1,1): world (1 + 0.5*2, 2 + 1, 3 + 2) = (2, 3, 5).
  EXPECT_EQ(std::vector<float>(xyz.begin() + 3, xyz.begin() + 6), (std::vector<float>{2, 3, 5}));
  EXPECT_EQ(vtk.Line(), "CELLS 5 25");
  const std::vector<int32_t> cells = vtk.Block<int32_t>(25);
  std::vector<int32_t> want;
  for (const auto& t : m.simplices)
    want.insert(want.end(), {4, int32_t(t[0]), int32_t(t[1]), int32_t(t[2]), int32_t(t[3])});
  EXPECT_EQ(cells, want);
  EXPECT_EQ(vtk.Line(), "CELL_TYPES 5");
  EXPECT_EQ(vtk.Block<int32_t>(5), std::vector<int32_t>(5, 10));
  EXPECT_EQ(vtk.Line(), "POINT_DATA 5");
  EXPECT_EQ(vtk.Line(), "SCALARS w float 1");
  EXPECT_EQ(vtk.Line(), "LOOKUP_TABLE default");
  // w = 100 + 0.25 * (1 or 2).
  EXPECT_EQ(vtk.Block<float>(5), (std::vector<float>{100.25f, 100.25f, 100.25f, 100.25f, 100.5f}));
  EXPECT_TRUE(vtk.AtEnd());
}

TEST(MeshIo, VtkTrianglesWithNormals) {
  const Mesh<3> m = Scaled(testing::TorusMesh(3));
  const std::string path = TempDir() + "/t.vtk";
  ASSERT_OK(WriteVtk(m, path, {.world = false}));
  VtkParser vtk(ReadFile(path));
  for (int i = 0; i < 4; ++i) vtk.Line();
  EXPECT_EQ(vtk.Line(), "POINTS 9 float");
  const std::vector<float> xyz = vtk.Block<float>(27);
  EXPECT_EQ(xyz[3], m.positions[1][0]);
  EXPECT_EQ(vtk.Line(), "CELLS 18 72");
  EXPECT_EQ(vtk.Block<int32_t>(72).size(), 72u);
  EXPECT_EQ(vtk.Line(), "CELL_TYPES 18");
  EXPECT_EQ(vtk.Block<int32_t>(18), std::vector<int32_t>(18, 5));
  EXPECT_EQ(vtk.Line(), "POINT_DATA 9");
  EXPECT_EQ(vtk.Line(), "NORMALS normals float");
  const std::vector<float> n = vtk.Block<float>(27);
  EXPECT_EQ(n[5], m.normals[1][2]);
  EXPECT_TRUE(vtk.AtEnd());
}

// VTK's own readers (python3-vtk9, installed with the benchmark references) open what we
// write, and slicing the 3-sphere SimplexBoundary at w between its two time
// values gives a closed surface: the 4 triangles around vertex 4.
TEST(MeshIo, VtkReadsOurFiles) {
  const std::string python = "/usr/bin/python3";
  ASSERT_EQ(testing::Run(python + " -c 'import vtkmodules.vtkIOLegacy'").exit_code, 0)
      << "VTK's Python modules are missing: deploy/install-deps.sh --bench installs them (python3-vtk9)";
  const std::string dir = TempDir();
  Mesh<4> m4 = testing::SimplexBoundary();
  m4.spacing = {1, 1, 1, 0.5};
  m4.origin = {0, 0, 0, 10};  // w is 10.5 or 11
  ASSERT_OK(WriteMesh(m4, dir + "/s.vtk"));
  const Mesh<3> m3 = Scaled(testing::TorusMesh(6));
  for (const std::string ext : {".vtk", ".ply", ".obj"}) ASSERT_OK(WriteMesh(m3, dir + "/t" + ext));
  const std::string script =
      "import vtkmodules.vtkIOLegacy as L, vtkmodules.vtkIOPLY as P, vtkmodules.vtkIOGeometry as G\n"
      "import vtkmodules.vtkFiltersCore as F\n"
      "d = '" +
      dir +
      "/'\n"
      "def load(reader, name):\n"
      "    reader.SetFileName(d + name); reader.Update(); return reader.GetOutput()\n"
      "s = load(L.vtkUnstructuredGridReader(), 's.vtk')\n"
      "c = F.vtkContourFilter(); c.SetInputData(s); c.SetValue(0, 10.75); c.Update()\n"
      "print(s.GetNumberOfPoints(), s.GetNumberOfCells(), s.GetCellType(0), s.GetPointData().GetScalars().GetName(),\n"
      "      c.GetOutput().GetNumberOfPoints(), c.GetOutput().GetNumberOfCells())\n"
      "t = load(L.vtkUnstructuredGridReader(), 't.vtk')\n"
      "print(t.GetNumberOfPoints(), t.GetNumberOfCells(), t.GetCellType(0), t.GetPointData().GetNormals() is not "
      "None)\n"
      "for r, n in ((P.vtkPLYReader(), 't.ply'), (G.vtkOBJReader(), 't.obj')):\n"
      "    o = load(r, n); print(o.GetNumberOfPoints(), o.GetNumberOfCells(), o.GetPointData().GetNormals() is not "
      "None)\n";
  testing::WriteFile(dir + "/check.py", script);
  const auto r = testing::Run(python + " " + dir + "/check.py");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "5 5 10 w 4 4\n36 72 5 True\n36 72 True\n36 72 True\n");
}

TEST(MeshIo, EmptyMeshes) {
  const std::string dir = TempDir();
  for (const std::string ext : {".ply", ".obj", ".vtk"}) ASSERT_OK(WriteMesh(Mesh<3>{}, dir + "/e" + ext));
  auto ply = ReadPly(dir + "/e.ply");
  ASSERT_OK(ply);
  EXPECT_TRUE(ply->positions.empty() && ply->simplices.empty());
  auto obj = ReadObj(dir + "/e.obj");
  ASSERT_OK(obj);
  EXPECT_TRUE(obj->positions.empty() && obj->simplices.empty());
  ASSERT_OK(WriteMesh(Mesh<4>{}, dir + "/e4.vtk"));
}

}  // namespace
}  // namespace ariso
