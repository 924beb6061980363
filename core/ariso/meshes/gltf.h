// glTF 2.0 binary (.glb) output of triangle meshes
// (https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html).
//
// One scene, one node, one mesh with one triangle primitive:
//   - draco = true (default): the primitive is compressed with
//     KHR_draco_mesh_compression (declared used and required): one buffer
//     view holds the EncodeDraco stream (draco_codec.h, the same
//     quantization as .drc), whose POSITION / NORMAL attributes are Draco
//     unique ids 0 / 1. The accessors carry no buffer view, as the extension
//     requires; their counts and POSITION's min/max are those of the decoded
//     stream (the encoder decodes what it wrote to know them).
//   - draco = false: float32 POSITION (and NORMAL) and uint32 indices, plain.
// Positions are in world units (origin + spacing * position) unless world =
// false; normals (when the mesh has them and `normals`) are unit vectors in
// the same frame. `to_world` (row-major 3x4, like Grid::index_to_world) becomes
// the node's matrix: GridFrameToWorld gives the one that maps the grid frame
// to a volume's index_to_world frame (a NIfTI file's scanner space). glTF's
// meters and +Y up are not imposed: units stay the volume's (often mm).
// An empty mesh gives a valid file whose node has no mesh.
//
//   GltfOptions o;  o.to_world = GridFrameToWorld(grid.spacing, grid.origin, *grid.index_to_world);
//   ARISO_RETURN_IF_ERROR(WriteGlb(mesh, "surface.glb", o));
#pragma once

#include <array>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/base/mesh.h"
#include "ariso/meshes/draco_codec.h"

namespace ariso {

struct GltfOptions {
  bool draco = true;                                 // KHR_draco_mesh_compression; else uncompressed buffers
  DracoOptions draco_options;                        // quantization and speed (normals: see `normals`)
  bool normals = true;                               // NORMAL when the mesh has normals
  bool world = true;                                 // origin + spacing * position; else grid index units
  std::optional<std::array<double, 12>> to_world{};  // the node's matrix, row-major 3x4; none: identity
};

absl::StatusOr<std::string> EncodeGlb(const Mesh<3>& mesh, const GltfOptions& options = {});
absl::Status WriteGlb(const Mesh<3>& mesh, const std::string& path, const GltfOptions& options = {});

// The map taking a grid-frame point p = origin + spacing * index to
// index_to_world's frame, L S^-1 (p - origin) + t, where index_to_world is
// [L | t] (Grid::index_to_world); row-major 3x4 like it.
std::array<double, 12> GridFrameToWorld(const std::array<double, 3>& spacing, const std::array<double, 3>& origin,
                                        const std::array<double, 12>& index_to_world);

}  // namespace ariso
