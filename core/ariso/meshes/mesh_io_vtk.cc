// Legacy VTK of mesh_io.h: the binary writer of triangles and of
// tetrahedra in R^4.
#include <bit>
#include <cstdint>
#include <limits>

#include "absl/strings/str_cat.h"
#include "ariso/base/mesh_world.h"
#include "ariso/base/status_macros.h"
#include "ariso/meshes/mesh_io.h"
#include "ariso/meshes/mesh_writer.h"

namespace ariso {
namespace {

using mesh_io_internal::BufferedWriter;
using mesh_io_internal::OutputNormal;

// Legacy VTK, shared by triangles (D = 3) and tetrahedra in R^4 (D = 4).
template <int D>
absl::Status WriteVtkImpl(const MeshChunks<D>& mesh, const std::string& path, const MeshWriteOptions& options) {
  const uint64_t cells = mesh.simplices;
  const uint64_t cell_ints = cells * (D + 1);
  if (cell_ints > static_cast<uint64_t>(std::numeric_limits<int32_t>::max()) ||
      mesh.vertices > static_cast<uint64_t>(std::numeric_limits<int32_t>::max())) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot write '", path, "': ", cells, " cells are too many for legacy VTK's 32-bit ints"));
  }
  constexpr auto kBig = std::endian::big;
  BufferedWriter out(path);
  ARISO_RETURN_IF_ERROR(out.status());
  const uint64_t n = mesh.vertices;
  // Points (x, y, z), then in 4D the scalar w, each in one pass.
  const auto put_positions = [&](int first, int last) {
    return mesh.each_vertices([&](const Mesh<D>& run) {
      for (const Point<D>& q : run.positions) {
        const Point<D> p = options.world ? ToWorld(run, q) : q;
        for (int a = first; a < last; ++a) out.Put(p[a], kBig);
      }
      return out.status();
    });
  };
  out.Write(
      D == 4 ? "# vtk DataFile Version 3.0\nariso tetrahedra in R^4: POINTS are x y z, scalar w is the 4th coordinate\n"
             : "# vtk DataFile Version 3.0\nariso triangle mesh\n");
  out.Write(absl::StrCat("BINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS ", n, " float\n"));
  ARISO_RETURN_IF_ERROR(put_positions(0, 3));
  out.Write(absl::StrCat("\nCELLS ", cells, " ", cell_ints, "\n"));
  ARISO_RETURN_IF_ERROR(mesh.each_simplices([&](std::span<const Simplex<D>> run) {
    for (const Simplex<D>& s : run) {
      out.Put(int32_t{D}, kBig);
      for (uint32_t v : s) out.Put(static_cast<int32_t>(v), kBig);
    }
    return out.status();
  }));
  out.Write(absl::StrCat("\nCELL_TYPES ", cells, "\n"));
  constexpr int32_t kCellType = D == 3 ? 5 : 10;  // VTK_TRIANGLE, VTK_TETRA
  for (uint64_t c = 0; c < cells; ++c) out.Put(kCellType, kBig);
  out.Write("\n");
  if constexpr (D == 4) {
    out.Write(absl::StrCat("POINT_DATA ", n, "\nSCALARS w float 1\nLOOKUP_TABLE default\n"));
    ARISO_RETURN_IF_ERROR(put_positions(3, 4));
    out.Write("\n");
  } else {
    if (options.normals && mesh.normals) {
      out.Write(absl::StrCat("POINT_DATA ", n, "\nNORMALS normals float\n"));
      ARISO_RETURN_IF_ERROR(mesh.each_vertices([&](const Mesh<3>& run) {
        for (size_t i = 0; i < run.normals.size(); ++i) {
          for (float x : OutputNormal(run, i, options)) out.Put(x, kBig);
        }
        return out.status();
      }));
      out.Write("\n");
    }
  }
  return out.Close();
}

template <int D>
absl::Status WriteVtkOf(const Mesh<D>& mesh, const std::string& path, const MeshWriteOptions& options) {
  ARISO_RETURN_IF_ERROR(ValidateMesh(mesh));
  return WriteVtkImpl(ChunksOf(mesh), path, options);
}

}  // namespace

absl::Status WriteVtk(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options) {
  return WriteVtkOf(mesh, path, options);
}

absl::Status WriteVtk(const Mesh<4>& mesh, const std::string& path, const MeshWriteOptions& options) {
  return WriteVtkOf(mesh, path, options);
}

absl::Status WriteVtk(const MeshChunks<3>& mesh, const std::string& path, const MeshWriteOptions& options) {
  return WriteVtkImpl(mesh, path, options);
}

absl::Status WriteVtk(const MeshChunks<4>& mesh, const std::string& path, const MeshWriteOptions& options) {
  return WriteVtkImpl(mesh, path, options);
}

}  // namespace ariso
