// A mesh as the file writers read it (mesh_io.h, tet_codec.h): its counts,
// its grid frame, and its vertices and simplices in order, run by run, as
// many passes as a writer needs. A Mesh in memory is one run of each
// (ChunksOf, no copy); a mesh written in parts (mesh_parts.h) is read back
// from its spool files a run at a time, so that no writer needs the whole
// mesh in memory.
//
//   const MeshChunks<3> chunks = ChunksOf(mesh);
//   ARISO_RETURN_IF_ERROR(chunks.each_vertices([&](const Mesh<3>& run) {
//     for (const Point<3>& p : run.positions) ...;   // run.normals: one per position, or empty
//     return absl::OkStatus();
//   }));
#pragma once

#include <cstdint>
#include <functional>
#include <span>

#include "absl/functional/function_ref.h"
#include "absl/status/status.h"
#include "ariso/base/mesh.h"

namespace ariso {

template <int D>
struct MeshChunks {
  uint64_t vertices = 0;
  uint64_t simplices = 0;
  bool normals = false;  // every vertex has one
  // The frame: grid_dims, spacing and origin of the mesh (its runs carry it
  // too, so that ToWorld(run, p) and NormalToWorld(run, n) apply).
  Mesh<D> frame;
  // Calls f on consecutive runs of vertices, from the first: each run's
  // positions (and normals), with the frame's grid_dims, spacing and origin
  // (a run's simplices are not part of it). Stops at f's first error, or a
  // read error.
  std::function<absl::Status(absl::FunctionRef<absl::Status(const Mesh<D>& run)> f)> each_vertices;
  // Calls f on consecutive runs of simplices, from the first.
  std::function<absl::Status(absl::FunctionRef<absl::Status(std::span<const Simplex<D>> run)> f)> each_simplices;
};

// `mesh` as one run of each; the mesh must outlive the result.
template <int D>
MeshChunks<D> ChunksOf(const Mesh<D>& mesh) {
  MeshChunks<D> out;
  out.vertices = mesh.positions.size();
  out.simplices = mesh.simplices.size();
  out.normals = !mesh.normals.empty();
  out.frame.grid_dims = mesh.grid_dims;
  out.frame.spacing = mesh.spacing;
  out.frame.origin = mesh.origin;
  out.each_vertices = [&mesh](absl::FunctionRef<absl::Status(const Mesh<D>&)> f) { return f(mesh); };
  out.each_simplices = [&mesh](absl::FunctionRef<absl::Status(std::span<const Simplex<D>>)> f) {
    return f(mesh.simplices);
  };
  return out;
}

}  // namespace ariso
