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

absl::Status WriteMesh(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options,
                       const DracoOptions& draco) {
  const std::string ext = Extension(path);
  if (ext == ".ply") return WritePly(mesh, path, options);
  if (ext == ".obj") return WriteObj(mesh, path, options);
  if (ext == ".vtk") return WriteVtk(mesh, path, options);
  if (ext == ".drc") return WriteDraco(mesh, path, draco, options.world);
  if (ext == ".glb") {
    GltfOptions gltf{
        .draco = options.glb_draco, .draco_options = draco, .normals = options.normals, .world = options.world};
    if (const auto& m = options.index_to_world)
      gltf.to_world = options.world ? GridFrameToWorld(mesh.spacing, mesh.origin, *m) : *m;
    return WriteGlb(mesh, path, gltf);
  }
  return absl::InvalidArgumentError(absl::StrCat("cannot write a triangle mesh to '", path, "': unknown extension '",
                                                 ext, "' (use .ply, .obj, .drc, .glb or .vtk)"));
}

absl::Status WriteMesh(const Mesh<4>& mesh, const std::string& path, const MeshWriteOptions& options,
                       const TetOptions& tet) {
  const std::string ext = Extension(path);
  if (ext == ".vtk") return WriteVtk(mesh, path, options);
  if (ext == ".tet") {
    ARISO_ASSIGN_OR_RETURN(std::string bytes, EncodeTet(mesh, tet));
    return WriteFileBytes(path, bytes);
  }
  return absl::InvalidArgumentError(absl::StrCat("cannot write a 4D tetrahedral mesh to '", path,
                                                 "': unknown extension '", ext, "' (tetrahedra go to .vtk or .tet)"));
}

}  // namespace ariso
