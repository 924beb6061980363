// Draco compression of triangle meshes (Draco 1.5.5, linked privately: no
// Draco header leaks through this one).
//
// EncodeDraco writes POSITION (and NORMAL when DracoOptions::normals and the
// mesh has normals) plus the triangles. Positions are quantized to
// `position_bits` on a power-of-two step aligned with the grid (about 5 %
// smaller than Draco's default), so the error per axis is below
// extent / (2^bits - 3) for 4 to 23 bits, extent being the largest side of
// the mesh's bounding box (Draco's default quantization, error
// extent / (2^bits - 1) / 2, outside that range). On that lattice no two
// points share a quantized position: a point whose lattice point is taken
// moves to the nearest free one within two steps (DracoReport::separated;
// error per axis then below 2.5 steps), so that a client welding by
// position (three.js mergeVertices, vtkCleanPolyData) gets the encoded
// topology; only when none is free do points share one
// (DracoReport::shared, also counted under Draco's own quantization); normals use Draco's octahedral quantization
// with `normal_bits`. With world = true positions are world coordinates
// (origin + spacing * position) and normals are transformed to world
// (componentwise / spacing, renormalized); otherwise grid index units.
//
// Draco reorders points and triangles: compare decoded meshes by counts and
// geometry, not by order. Below speed 10 (Edgebreaker) Draco also drops
// points no triangle uses and duplicates points at non-manifold edges and
// vertices, so point counts are kept only for manifold meshes without unused
// points; speed 10 (sequential coding) keeps points and triangles as given. The decoded Mesh<3> holds the
// positions as encoded (world or index units, the file does not say), with
// identity spacing/origin and unknown grid_dims (all 0).
//
// Empty meshes (no triangles): Draco 1.5.5 cannot encode them (Edgebreaker
// refuses, the sequential coder crashes), so EncodeDraco returns the empty
// string and DecodeDraco("") returns an empty mesh; WriteDraco writes a
// zero-byte file. Draco's own tools do not read a zero-byte file. Below
// speed 10 Draco drops triangles that repeat a vertex index, and refuses a
// mesh made only of them (InvalidArgument).
//
// DecodeDraco treats its input as untrusted: malformed, truncated or
// non-triangle-mesh input gives an error Status (InvalidArgument), never a
// crash. It reads the bytes in place.
//
// Cost: encoding holds a Draco copy of the mesh (~12 bytes per point per
// attribute + 12 bytes per triangle) plus the output; speeds and bytes per
// triangle are in /work/shared/STACK.md (≈1.2 B/triangle at 14 bits, speed 7).
//
//   DracoOptions opt;  opt.position_bits = 11;
//   ARISO_ASSIGN_OR_RETURN(std::string bytes, EncodeDraco(mesh, opt));
//   ARISO_ASSIGN_OR_RETURN(Mesh<3> back, DecodeDraco(bytes));
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/base/mesh.h"

namespace ariso {

struct DracoOptions {
  int position_bits = 14;  // 1..30
  int normal_bits = 10;    // 1..30
  int speed = 5;           // 0 slowest/best .. 10 fastest; used for encoding and decoding speed
  bool normals = false;    // encode normals when the mesh has them
};

// What quantization did to the points of an encoded mesh.
struct DracoReport {
  int64_t separated = 0;  // moved to a free lattice point next to theirs
  int64_t shared = 0;     // sharing a quantized position with an earlier point
};

// InvalidArgument when a field is out of range.
absl::Status ValidateDracoOptions(const DracoOptions& options);

// InvalidArgument for bad options, out-of-range indices, normals whose count
// differs from the positions', or non-finite coordinates.
absl::StatusOr<std::string> EncodeDraco(const Mesh<3>& mesh, const DracoOptions& options, bool world = true,
                                        DracoReport* report = nullptr);

absl::StatusOr<Mesh<3>> DecodeDraco(std::string_view bytes);

// EncodeDraco, then writes the bytes to `path` (errors name the path).
absl::Status WriteDraco(const Mesh<3>& mesh, const std::string& path, const DracoOptions& options, bool world = true,
                        DracoReport* report = nullptr);

}  // namespace ariso
