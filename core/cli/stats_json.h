// The JSON the command lines write: the stats of `ariso extract --stats` and
// `ariso-client --stats` (one object with the keys listed in
// ariso/product/extract_stats.h), and a volume's description (`ariso info
// --json`, `ariso-client info`).
//
//   ARISO_RETURN_IF_ERROR(WriteText("-", ExtractStatsJson(stats)));
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ariso/analysis/mesh_distance.h"
#include "ariso/base/json.h"
#include "ariso/product/extract_stats.h"

namespace ariso {

std::string ExtractStatsJson(const ExtractStats& stats);

// A volume as `ariso info --json` and `ariso-client info` describe it: the
// keys input (ariso) or id (ariso-client), dimension, grid, type, spacing,
// origin, index_to_world (when the file has an affine), min, max,
// non_finite, bytes; and from a server description, default_isovalue
// (when the catalog gives one) and histogram.
struct VolumeFacts {
  std::string input, id;  // one of the two
  int dimension = 3;
  std::vector<int64_t> grid;
  std::string type;
  std::vector<double> spacing, origin, index_to_world;
  double min = 0, max = 0;
  int64_t non_finite = 0;
  int64_t bytes = 0;
  std::string description;
  std::optional<double> default_isovalue;
  std::vector<uint64_t> histogram;
};
std::string VolumeFactsJson(const VolumeFacts& facts);

// "reference_to_mesh": {"mean", "p99", "max", "samples"}, "mesh_to_reference": {...}
void WriteDistanceMembers(JsonWriter& j, const MeshDistance& d);

}  // namespace ariso
