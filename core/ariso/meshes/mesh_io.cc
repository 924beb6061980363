// WriteMesh of mesh_io.h: the writer picked by the file's extension.
#include "ariso/meshes/mesh_io.h"

#include <filesystem>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

std::string Extension(const std::string& path) {
  return absl::AsciiStrToLower(std::filesystem::path(path).extension().string());
}

}  // namespace

bool WritesChunks(int dimension, const std::string& path) {
  const std::string ext = Extension(path);
  return dimension == 3 ? ext == ".ply" || ext == ".obj" || ext == ".vtk" : ext == ".vtk" || ext == ".tet";
}

absl::Status WriteMesh(const MeshChunks<3>& mesh, const std::string& path, const MeshWriteOptions& options) {
  const std::string ext = Extension(path);
  if (ext == ".ply") return WritePly(mesh, path, options);
  if (ext == ".obj") return WriteObj(mesh, path, options);
  if (ext == ".vtk") return WriteVtk(mesh, path, options);
  return absl::InvalidArgumentError(absl::StrCat("cannot write a triangle mesh to '", path, "': unknown extension '",
                                                 ext, "' (use .ply, .obj, .drc, .glb or .vtk)"));
}

absl::Status WriteMesh(const MeshChunks<4>& mesh, const std::string& path, const MeshWriteOptions& options,
                       const TetOptions& tet) {
  const std::string ext = Extension(path);
  if (ext == ".vtk") return WriteVtk(mesh, path, options);
  if (ext == ".tet") return WriteTet(mesh, path, tet);
  return absl::InvalidArgumentError(absl::StrCat("cannot write a 4D tetrahedral mesh to '", path,
                                                 "': unknown extension '", ext, "' (tetrahedra go to .vtk or .tet)"));
}

absl::Status WriteMesh(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options,
                       const DracoOptions& draco) {
  const std::string ext = Extension(path);
  if (ext == ".drc") return WriteDraco(mesh, path, draco, options.world);
  if (ext == ".glb") {
    GltfOptions gltf{
        .draco = options.glb_draco, .draco_options = draco, .normals = options.normals, .world = options.world};
    if (const auto& m = options.index_to_world)
      gltf.to_world = options.world ? GridFrameToWorld(mesh.spacing, mesh.origin, *m) : *m;
    return WriteGlb(mesh, path, gltf);
  }
  if (WritesChunks(3, path)) ARISO_RETURN_IF_ERROR(ValidateMesh(mesh));
  return WriteMesh(ChunksOf(mesh), path, options);
}

absl::Status WriteMesh(const Mesh<4>& mesh, const std::string& path, const MeshWriteOptions& options,
                       const TetOptions& tet) {
  if (WritesChunks(4, path)) ARISO_RETURN_IF_ERROR(ValidateMesh(mesh));
  return WriteMesh(ChunksOf(mesh), path, options, tet);
}

}  // namespace ariso
