// The compact binary encoding of tetrahedral meshes (".tet", and
// MESH_ENCODING_ARISO_TET in ariso.v1): quantized positions plus delta-coded
// indices, deflated. The byte layout is specified in docs/tet-format.md.
//
// Positions are kept in grid index units with the grid's dims, spacing and
// origin, so a decoded mesh slices and checks like the original. Each axis is
// quantized on a power-of-two step aligned with the grid (the smallest
// 2^e >= extent / (2^bits - 1)): grid coordinates (integers, such as the
// border planes and the frames) stay exact, and the error per axis is below
// extent / (2^bits - 1). Normals are not encoded.
//
// Size: 3.8 bytes per tetrahedron (full resolution) and 4.3 (adaptive) on
// the moving spheres at 16 bits, all included; in memory a Mesh<4> costs 16
// bytes per tetrahedron plus 16 per vertex. Encoding and
// decoding are linear; decoding holds the deflated and the inflated streams
// (up to 40 bytes per tetrahedron) besides the mesh.
//
// DecodeTet is safe for untrusted input: every count, size and index is
// checked before use, and a malformed buffer gives DataLossError (never a
// crash or an allocation beyond what the buffer's sizes can justify).
//
//   ARISO_ASSIGN_OR_RETURN(std::string bytes, EncodeTet(tets, {.position_bits = 16}));
//   ARISO_ASSIGN_OR_RETURN(Mesh<4> back, DecodeTet(bytes));
#pragma once

#include <string>
#include <string_view>

#include "absl/status/statusor.h"
#include "ariso/base/mesh.h"
#include "ariso/meshes/mesh_chunks.h"

namespace ariso {

struct TetOptions {
  int position_bits = 16;  // 4 .. 24
};

// Errors: InvalidArgument for bits outside 4..24 or an invalid mesh
// (ValidateMesh); ResourceExhausted past 2^32 - 1 vertices.
absl::StatusOr<std::string> EncodeTet(const Mesh<4>& mesh, const TetOptions& options = {});
// The same bytes written to `path` from a mesh read run by run, taken to be
// valid (mesh_parts.h checks its parts), holding neither the stream nor the
// mesh: about 1 MB beside what the runs hold. Errors: EncodeTet's, and I/O
// errors naming the path.
absl::Status WriteTet(const MeshChunks<4>& mesh, const std::string& path, const TetOptions& options = {});

absl::StatusOr<Mesh<4>> DecodeTet(std::string_view bytes);

}  // namespace ariso
