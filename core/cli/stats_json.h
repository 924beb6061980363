// The stats JSON of `ariso extract --stats` and `ariso-client --stats`: one
// object with the keys listed in ariso/product/extract_stats.h.
//
//   ARISO_RETURN_IF_ERROR(WriteText("-", ExtractStatsJson(stats)));
#pragma once

#include <string>

#include "ariso/analysis/mesh_distance.h"
#include "ariso/base/json.h"
#include "ariso/product/extract_stats.h"

namespace ariso {

std::string ExtractStatsJson(const ExtractStats& stats);

// "reference_to_mesh": {"mean", "p99", "max", "samples"}, "mesh_to_reference": {...}
void WriteDistanceMembers(JsonWriter& j, const MeshDistance& d);

}  // namespace ariso
