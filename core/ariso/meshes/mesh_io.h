// Mesh files: PLY, OBJ and legacy VTK writers, PLY and OBJ readers, and a
// writer that picks the format from the file extension (one source file per
// format, mesh_io_ply.cc, mesh_io_obj.cc, mesh_io_vtk.cc; WriteMesh in
// mesh_io.cc).
//
// Formats written:
//  - .ply  binary little-endian: `float x y z`, then `float nx ny nz` when the
//          mesh has normals and options.normals; faces as
//          `list uchar int vertex_indices` (`uint` when there are more than
//          2^31 points).
//  - .obj  text: `v x y z`, `vn` lines when normals, `f a b c` (1-based) or
//          `f a//a b//b c//c` with normals. Floats are printed in their
//          shortest exact form, so a read gives back the same floats.
//  - .vtk  legacy VTK 3.0, BINARY (big-endian, as that format requires),
//          DATASET UNSTRUCTURED_GRID. Mesh<4>: POINTS are world (x, y, z),
//          CELLS are tetrahedra (type 10), POINT_DATA has SCALARS `w` (float):
//          the 4th coordinate in world units (time), so ParaView can open the
//          file and contour on w to slice. Mesh<3>: triangles (type 5) and,
//          with normals, POINT_DATA NORMALS. Legacy cells use 32-bit ints, so
//          5 * tetrahedra (4 * triangles) must stay below 2^31.
//  - .drc  Draco (see draco_codec.h; DracoOptions decides normals and bits).
//  - .glb  glTF 2.0 binary (gltf.h), with KHR_draco_mesh_compression (the
//          DracoOptions' bits and speed, normals by options.normals) unless
//          options.glb_draco is false; its node matrix from
//          options.index_to_world when set.
//  - .tet  Mesh<4> in the compact encoding of tet_codec.h.
// Tests check that Debian's draco_encoder reads our .ply and .obj, and (when
// python3-vtk9 is installed) that VTK 9's readers read .ply, .obj and .vtk and
// that contouring a 4D .vtk on w slices it.
//
// options.world (default) writes origin + spacing * position; normals then
// become componentwise normal / spacing, renormalized. With world = false
// positions stay in grid index units. Spacing is assumed positive.
//
// Every writer first checks the mesh (indices in range, one normal per point
// or none, finite coordinates) and returns InvalidArgument otherwise; I/O
// failures return a Status naming the path. Writers stream through a 1 MB
// buffer (no copy of the mesh); files are written in place (a failed write
// can leave a partial file).
//
// Readers (for tests and comparison tools) read the whole file into memory
// (file size + the mesh) and return an error Status, never crash, on
// malformed input. ReadPly takes binary little-endian PLY with any scalar
// property types, extra properties and elements (skipped), list count types
// uchar/ushort/uint/... and index types int/uint/...; polygons are split into
// triangle fans. ReadObj takes v / vn / f (`a`, `a/t`, `a//n`, `a/t/n`,
// negative = relative), fans polygons, and keeps normals only when there is
// one `vn` per `v` and every face uses normal index == vertex index. Read
// meshes have identity spacing/origin and unknown grid_dims (0).
//
//   MeshWriteOptions opt;  opt.normals = false;
//   ARISO_RETURN_IF_ERROR(WriteMesh(mesh, "out/surface.ply", opt));
//   ARISO_ASSIGN_OR_RETURN(Mesh<3> back, ReadPly("out/surface.ply"));
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/base/mesh.h"
#include "ariso/base/mesh_world.h"
#include "ariso/meshes/draco_codec.h"
#include "ariso/meshes/gltf.h"
#include "ariso/meshes/mesh_chunks.h"
#include "ariso/meshes/tet_codec.h"
#include "ariso/meshes/validate_mesh.h"
#include "ariso/volumes/file_bytes.h"

namespace ariso {

struct MeshWriteOptions {
  bool world = true;    // origin + spacing * position; else grid index units
  bool normals = true;  // write normals when the mesh has them (PLY, OBJ, VTK, glb)
  // The volume's Grid::index_to_world, for formats that hold a transform
  // (.glb: the node's matrix maps the written frame to that one).
  std::optional<std::array<double, 12>> index_to_world{};
  bool glb_draco = true;  // .glb: KHR_draco_mesh_compression; else plain float32/uint32 buffers
};

absl::Status WritePly(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options = {});
absl::Status WriteObj(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options = {});
absl::Status WriteVtk(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options = {});
absl::Status WriteVtk(const Mesh<4>& mesh, const std::string& path, const MeshWriteOptions& options = {});
// The same bytes from a mesh read run by run (mesh_chunks.h), which they
// take to be valid: the mesh_parts.h writer checks each part as it comes.
absl::Status WritePly(const MeshChunks<3>& mesh, const std::string& path, const MeshWriteOptions& options = {});
absl::Status WriteObj(const MeshChunks<3>& mesh, const std::string& path, const MeshWriteOptions& options = {});
absl::Status WriteVtk(const MeshChunks<3>& mesh, const std::string& path, const MeshWriteOptions& options = {});
absl::Status WriteVtk(const MeshChunks<4>& mesh, const std::string& path, const MeshWriteOptions& options = {});

// Dispatches on the extension (case-insensitive): .ply, .obj, .drc, .glb, .vtk for
// Mesh<3>; .vtk and .tet (tet_codec.h; `options` do not apply) for Mesh<4>. Other extensions: InvalidArgument naming
// the path and the accepted extensions.
absl::Status WriteMesh(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options = {},
                       const DracoOptions& draco = {});
absl::Status WriteMesh(const Mesh<4>& mesh, const std::string& path, const MeshWriteOptions& options = {},
                       const TetOptions& tet = {});

// Whether a mesh of `dimension` read run by run can be written to `path`:
// .ply, .obj, .vtk in 3D, .vtk, .tet in 4D (.drc and .glb are encoded from
// the whole mesh).
bool WritesChunks(int dimension, const std::string& path);
// WriteMesh of a mesh read run by run, for those extensions; others:
// InvalidArgument.
absl::Status WriteMesh(const MeshChunks<3>& mesh, const std::string& path, const MeshWriteOptions& options = {});
absl::Status WriteMesh(const MeshChunks<4>& mesh, const std::string& path, const MeshWriteOptions& options = {},
                       const TetOptions& tet = {});

absl::StatusOr<Mesh<3>> ReadPly(const std::string& path);
absl::StatusOr<Mesh<3>> ReadObj(const std::string& path);

// The same readers on bytes already in memory; `name` is used in errors.
absl::StatusOr<Mesh<3>> ParsePly(std::string_view bytes, const std::string& name = "<memory>");
absl::StatusOr<Mesh<3>> ParseObj(std::string_view bytes, const std::string& name = "<memory>");

}  // namespace ariso
