// The Extract response header (ariso.v1 ExtractHeader) and the stats of
// `ariso extract --stats` (extract_stats.h): one conversion each way, for
// the server and ariso-client alike.
//
// The header carries every ExtractStats field but these: slices, error and
// band_sides (the CLI's own), topology_dimension (FromProto derives it from
// the encoding: 4 for .tet, else 3), and of the topology its vertices,
// simplices, component_simplices, inconsistent_faces and invalid_simplices.
// The Draco report is read only from a Draco header. The service sets the
// header's bounds, encoding and part sizes itself (they describe the bytes sent).
//
//   v1::ExtractHeader h;
//   ToProto(stats, &h);
//   ExtractStats back = FromProto(h);
#pragma once

#include "ariso/product/extract_stats.h"
#include "isosurface.pb.h"

namespace ariso {

void ToProto(const ExtractStats& stats, v1::ExtractHeader* header);
ExtractStats FromProto(const v1::ExtractHeader& header);

// Cache use, named as in the stats (CacheUseName).
v1::CacheResult ToProto(CacheUse use);
CacheUse FromProto(v1::CacheResult result);
void ToProto(const CacheReport& report, v1::CacheUse* out);
CacheReport FromProto(const v1::CacheUse& use);

// The parts the Prepare response shares with the header.
void ToProto(const AdaptiveCounts& counts, v1::AdaptiveCounts* out);
void ToProto(const StageSeconds& seconds, google::protobuf::RepeatedPtrField<v1::StageTime>* out);
void ToProto(const WorkEstimate& work, v1::WorkEstimate* out);
WorkEstimate FromProto(const v1::WorkEstimate& work);

}  // namespace ariso
