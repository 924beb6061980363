// Writing a mesh that comes in parts without holding it: the welded bricks
// of a bricked extraction (bricked.h), written as each is welded.
//
// A part brings the mesh's next vertices (its positions, and normals) and
// simplices that index the whole mesh's vertices, those of earlier parts
// and its own. The parts go to spool files beside the output
// (`PATH.positions.spool`, `.normals.spool`, `.simplices.spool`), and
// Close() writes PATH from them run by run (mesh_chunks.h): the same bytes
// WriteMesh (mesh_io.h) writes of the whole mesh, for the extensions
// WritesChunks accepts (.ply, .obj, .vtk in 3D; .vtk, .tet in 4D). The
// spool files are removed by Close() and by the destructor.
//
// Memory: three write buffers of 1 MB, and at Close() runs of 65,536
// vertices or simplices. Disk: the spool, 4*D bytes per vertex (twice with
// normals) and 4*D per simplex, beside the output until Close() ends.
//
//   ARISO_ASSIGN_OR_RETURN(auto writer, MeshPartsWriter<3>::Open("out.ply", frame));
//   for (each part) ARISO_RETURN_IF_ERROR(writer->Add(part));
//   ARISO_RETURN_IF_ERROR(writer->Close());
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/base/mesh.h"
#include "ariso/meshes/mesh_io.h"

namespace ariso {
namespace mesh_io_internal {
class BufferedWriter;
}  // namespace mesh_io_internal

template <int D>
class MeshPartsWriter {
 public:
  // `frame`: the mesh's grid_dims, spacing and origin (its positions and
  // simplices are not looked at). Errors: InvalidArgument for an extension
  // WritesChunks refuses; I/O errors creating the spool files.
  static absl::StatusOr<std::unique_ptr<MeshPartsWriter>> Open(const std::string& path, const Mesh<D>& frame,
                                                               const MeshWriteOptions& options = {},
                                                               const TetOptions& tet = {});
  ~MeshPartsWriter();
  MeshPartsWriter(const MeshPartsWriter&) = delete;
  MeshPartsWriter& operator=(const MeshPartsWriter&) = delete;

  // Appends a part. InvalidArgument, and nothing of the part kept, for one
  // that ValidateMesh would refuse in the whole mesh: a simplex index beyond
  // the vertices so far, a non-finite coordinate, normals for some
  // positions only, or on some parts and not others. I/O errors of the
  // spool.
  absl::Status Add(const Mesh<D>& part);
  // Writes the file and removes the spool; the first error of the spool
  // or of the writer.
  absl::Status Close();

  uint64_t vertices() const { return vertices_; }
  uint64_t simplices() const { return simplices_; }

 private:
  MeshPartsWriter(std::string path, const Mesh<D>& frame, const MeshWriteOptions& options, const TetOptions& tet);
  void RemoveSpool() const;

  std::string path_;
  MeshChunks<D> chunks_;  // the frame, counts and readers of the spool
  MeshWriteOptions options_;
  TetOptions tet_;
  std::unique_ptr<mesh_io_internal::BufferedWriter> positions_, normals_, simplices_file_;
  uint64_t vertices_ = 0, simplices_ = 0;  // chunks_.normals is set once vertices_ > 0
};

}  // namespace ariso
