// Welding the meshes of bricks into one mesh of the volume (docs/bricks.md).
//
// A brick is a box of the volume's grid whose mesh was extracted on its own
// grid (vertex 0 of the brick's grid is volume vertex `offset`), with the
// faces it shares with neighbours cut into unit squares
// (PartitionOptions::unit_faces). On such a face, a vertex lies on a unit
// grid edge of the face and both sides compute it from the same two samples,
// so the welder makes it once: it keys the vertex by that edge in the
// volume's indices. Every other vertex belongs to one brick and is new.
// Positions move by the brick's offset; a seam vertex keeps the position and
// normal of the first brick that made it (bricks compute both from the same
// samples: the normals from a halo of one sample, bricked.h).
//
// Vertices and simplices come in the order the bricks are added; the result
// is the same for any thread count of the bricks' own extraction. Given
// `parts`, the welder hands each brick's new vertices and its simplices (in
// the welded mesh's numbering) to it instead of keeping them, and Finish()
// gives a mesh with the frame alone.
// Bricks come in volume order (x fastest; a skipped brick is simply not
// added): a seam vertex is forgotten once the last brick that shares it is
// added, so the table holds only the seams ahead of the bricks welded.
// Memory: the welded mesh (mesh.h) unless `parts`, plus about 40 bytes per
// seam vertex still to be shared (on a slab of bricks in 3D: the faces
// between the bricks welded and those to come).
//
//   BrickWelder<3> welder(volume.dims, volume.spacing, volume.origin);
//   for (each brick) ARISO_RETURN_IF_ERROR(welder.Add(std::move(mesh), edges, offset, unit_faces));
//   Mesh<3> whole = std::move(welder).Finish();
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "ariso/base/mesh.h"

namespace ariso {

// Where a welder hands its parts (see above).
template <int D>
using MeshParts = std::function<absl::Status(Mesh<D> part)>;

template <int D>
class BrickWelder {
 public:
  // The volume's grid: its vertex counts and index-to-world map (grid.h);
  // its bricks' side in cubes (bricked.h).
  BrickWelder(const std::array<int64_t, D>& dims, const std::array<double, D>& spacing,
              const std::array<double, D>& origin, int brick, MeshParts<D> parts = {});

  // Adds the mesh of the brick whose grid starts at volume vertex `offset`;
  // `vertex_edges` are its vertices' edges (ElementExtractOptions) in the
  // brick grid's indices, `seams` the brick's faces shared with a neighbour.
  // Internal when a vertex on a seam does not lie on a unit grid edge of it
  // (a brick made without unit faces); ResourceExhausted past 2^32 - 1
  // vertices; the errors of `parts`.
  absl::Status Add(Mesh<D> mesh, const std::vector<std::array<int64_t, 2>>& vertex_edges,
                   const std::array<int64_t, D>& offset, const std::array<std::array<bool, 2>, D>& seams);

  // Distinct seam vertices made so far.
  int64_t seam_vertices() const { return seam_vertices_; }

  Mesh<D> Finish() &&;

 private:
  MeshParts<D> parts_;
  Mesh<D> mesh_;           // the welded mesh, or (with parts_) its frame
  uint64_t vertices_ = 0;  // welded so far
  bool has_normals_ = false;
  int64_t brick_ = 1;
  std::array<int64_t, D> bricks_{};              // per axis
  absl::flat_hash_map<int64_t, uint32_t> seam_;  // volume edge key -> vertex
  // The keys of seam_ by the last brick (linear id) that shares them.
  std::map<int64_t, std::vector<int64_t>> expiring_;
  int64_t seam_vertices_ = 0;
};

}  // namespace ariso
