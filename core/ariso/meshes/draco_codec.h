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
// Parts: EncodeDracoParts splits the triangles into up to `parts` runs of
// consecutive triangles (extraction's order is spatially coherent; at least
// kMinPartTriangles each) and encodes each as its own Draco stream, all at
// once on the TBB pool: on two cores a ~290,000-triangle surface encodes in
// ~80 ms instead of ~165 ms, for ~2 % more bytes. All parts share the
// lattice, and points are snapped apart before the split, so a point on a
// seam between parts decodes to the same position in each, and welding the
// parts by position (DecodeDracoParts) gives the single stream's points and
// triangles (up to Draco's splits, below). Without the aligned lattice (below 4 or above 23 bits, one
// point) the mesh stays one stream.
//
// DecodeDraco treats its input as untrusted: malformed, truncated or
// non-triangle-mesh input gives an error Status (InvalidArgument), never a
// crash. It reads the bytes in place. Before Draco decodes, the stream's
// connectivity header must claim at most 1024 faces and points per byte of
// the stream (Draco 1.5.5 sizes its tables by the claim: 3 KB could ask for
// 10 GB), and be bitstream 2.2 without metadata (what Draco 1.4-1.5, and so
// every ariso server, writes); others are refused.
//
// Cost: encoding holds a Draco copy of the mesh (~12 bytes per point per
// attribute + 12 bytes per triangle) plus the output; speeds and bytes per
// triangle are in docs/service.md, "Measured" (≈1.1–1.6 B/triangle at 14 bits).
//
//   DracoOptions opt;  opt.position_bits = 11;
//   ARISO_ASSIGN_OR_RETURN(std::string bytes, EncodeDraco(mesh, opt));
//   ARISO_ASSIGN_OR_RETURN(Mesh<3> back, DecodeDraco(bytes));
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "ariso/base/mesh.h"

namespace ariso {

struct DracoOptions {
  int position_bits = 14;  // 1..30
  int normal_bits = 10;    // 1..30
  // 0..10, Draco's speed: 0-4 valence Edgebreaker, 5-7 Edgebreaker with
  // multi-parallelogram prediction, 8-9 with parallelogram prediction, 10
  // sequential. On ariso's meshes 8 is 5-12 % smaller than 5, as fast to
  // encode and 1.5x as fast to decode (docs/service.md); 10 encodes in a
  // third of the time and sends ~6x the bytes; 0 is the smallest.
  int speed = 8;
  bool normals = false;  // encode normals when the mesh has them
  int parts = 1;         // EncodeDracoParts: at most this many streams, 1..kMaxDracoParts
};

inline constexpr int kMaxDracoParts = 16;
inline constexpr size_t kMinPartTriangles = 16384;

// A mesh as consecutive Draco streams: `bytes` holds them one after the
// other, `part_bytes` their sizes (both empty for an empty mesh).
struct DracoParts {
  std::string bytes;
  std::vector<uint64_t> part_bytes;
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
// One stream (options.parts is not used).
absl::StatusOr<std::string> EncodeDraco(const Mesh<3>& mesh, DracoOptions options, bool world = true,
                                        DracoReport* report = nullptr);
absl::StatusOr<DracoParts> EncodeDracoParts(const Mesh<3>& mesh, const DracoOptions& options, bool world = true,
                                            DracoReport* report = nullptr);

absl::StatusOr<Mesh<3>> DecodeDraco(std::string_view bytes);
// The streams of EncodeDracoParts welded into one mesh: points at one
// position become one point. That joins the seams, and also the points
// Draco splits where the triangles around a point do not form one fan
// (which a seam can cause in a part), so with DracoReport::shared == 0 the
// result is the encoded mesh itself (DecodeDraco of a single stream keeps
// Draco's splits). No size or one: DecodeDraco(bytes).
// InvalidArgument when the sizes do not add up to `bytes` (or one is 0), when some parts have normals and others
// not, or as DecodeDraco.
absl::StatusOr<Mesh<3>> DecodeDracoParts(std::string_view bytes, const std::vector<uint64_t>& part_bytes);

// EncodeDraco, then writes the bytes to `path` (errors name the path).
absl::Status WriteDraco(const Mesh<3>& mesh, const std::string& path, const DracoOptions& options, bool world = true,
                        DracoReport* report = nullptr);

}  // namespace ariso
