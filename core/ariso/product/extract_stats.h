// The stats of one extraction: what `ariso extract --stats` writes as JSON
// (core/cli/stats_json.h) and the service's response header carries. As JSON:
//
//   {"dimension": 3, "mode": "full" | "adaptive", "isovalue": 0.5, "grid": [64, 64, 64],
//    "vertices": V, "triangles": T, "tetrahedra": 0,
//    a 4D slice (--time): "time": t; vertices and triangles are the slice's,
//                         tetrahedra the 4D isosurface's, topology the slice's,
//    a slice sequence (--times): "slices": [{"time", "file", "vertices", "triangles",
//                                            "topology", "seconds"}, ...],
//    an interval volume: "isovalues": [s1, ...], "interval_volume": world volume of the
//                        tetrahedra; triangles and topology are the boundary surface's
//                        (or the slice's, with --time),
//    adaptive only: "band": [lo, hi], "min_component", "max_box", "ratio",
//                   "cleanup_vertices", "boxes", "balanced_boxes", "elements",
//                   "all_elements", "hanging_moved", "refinements",
//    bricked (--brick N, bricked.h): "bricks": {"brick", "bricks", "skipped",
//                                              "seam_vertices"}; the adaptive counts
//                                              are summed over the bricks,
//    "topology": {"components", "euler", "euler_per_component": [...],
//                 "boundary_edges", "border_boundary_edges", "nonmanifold_edges",
//                 "orientation_consistent",
//                 4D only: "boundary_faces", "border_boundary_faces", "nonmanifold_faces"},
//    with --error: "error": {"reference_to_mesh": {"mean", "p99", "max", "samples"},
//                            "mesh_to_reference": {...}}   (voxel units),
//                  and with a band "band_sides": {"vertices", "wrong", "wrong_far",
//                                                "max_wrong_distance"} (band_sides.h)
//    writing or sending Draco: "draco": {"separated", "shared"} (points quantization
//                                        moved apart, points still sharing a position;
//                                        draco_codec.h)
//    "work": {"estimate_bytes", "kind", "terms": {...}} (work_estimate.h: what the
//            computation was, or would be, admitted with), and from ariso extract
//            "peak_bytes": resident memory measured above what the loaded volume held
//    "seconds": {"load", <pipeline stages>, "total", ...},
//    from the service (ariso-client): "cache": {"flags", "partition", "mesh": "hit" | "miss" | "unused"},
//                                     "bytes": encoded mesh bytes}
//
// The adaptive stages are "cleanup", "flags", "partition", "conform" and
// "extract"; full resolution has one, "extract". `boxes` counts the initial
// partition, `elements` the contracted elements that can carry surface,
// `hanging_moved` the distinct vertices moved, `refinements` the boxes
// halved by the topology fix (conform.h).
//
// `boundary_edges` counts boundary faces that are not on the grid border
// (cracks). In 4D the codimension-1 faces of the tetrahedra are triangles:
// they are reported as `boundary_faces`, `border_boundary_faces` and
// `nonmanifold_faces`, and under the 3D names as well, so one check reads
// the same keys in both dimensions.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ariso/analysis/band_sides.h"
#include "ariso/analysis/mesh_check.h"
#include "ariso/analysis/mesh_distance.h"
#include "ariso/base/monitor.h"  // StageSeconds
#include "ariso/extract/isosurface.h"
#include "ariso/meshes/draco_codec.h"
#include "ariso/product/work_memory.h"

namespace ariso {

// Where a service request's stage came from: one of the server's caches
// (hit), computed and put there (miss), or no such stage (not used).
enum class CacheUse { kNotUsed, kHit, kMiss };
// "unused", "hit", "miss": the names the stats JSON, the client's summary and
// the server's log use.
constexpr const char* CacheUseName(CacheUse use) {
  return use == CacheUse::kHit ? "hit" : use == CacheUse::kMiss ? "miss" : "unused";
}
struct CacheReport {
  CacheUse flags = CacheUse::kNotUsed;
  CacheUse partition = CacheUse::kNotUsed;
  CacheUse mesh = CacheUse::kNotUsed;
  CacheUse tets = CacheUse::kNotUsed;  // "tetrahedra": the 4D isosurface slices are cut from
};

struct ExtractStats {
  int dimension = 3;
  std::string mode = "full";
  double isovalue = 0;
  std::vector<int64_t> grid;
  int64_t vertices = 0;
  int64_t triangles = 0;
  int64_t tetrahedra = 0;
  std::optional<double> time;              // a slice of the 4D isosurface
  std::vector<double> isovalues;           // an interval volume's (then `isovalue` is unused)
  std::optional<double> interval_volume;   // world units
  std::optional<AdaptiveCounts> adaptive;  // mode "adaptive" only
  std::optional<BrickCounts> bricks;       // bricked extraction only
  std::optional<MeshTopology> topology;
  int topology_dimension = 3;  // of the mesh `topology` describes: triangles 3, tetrahedra 4
  struct Slice {
    double time = 0;
    std::string file;
    int64_t vertices = 0, triangles = 0;
    std::optional<MeshTopology> topology;
    double seconds = 0;
  };
  std::vector<Slice> slices;               // a slice sequence
  std::optional<MeshDistance> error;       // against full resolution (extract --error)
  std::optional<BandSides> band_sides;     // with --error and a band
  std::optional<DracoReport> draco;        // a Draco mesh was written or sent
  std::optional<WorkEstimate> work;        // the computation's estimated working memory (work_estimate.h)
  std::optional<int64_t> work_peak_bytes;  // ariso extract: the peak measured (resident memory above the load's)
  StageSeconds seconds;                    // written in order
  // The service's response header only.
  std::optional<CacheReport> cache;
  std::optional<int64_t> bytes;
};

template <int D>
ExtractStats MakeExtractStats(const Mesh<D>& mesh, double isovalue, std::string mode) {
  ExtractStats s;
  s.dimension = D;
  s.mode = std::move(mode);
  s.isovalue = isovalue;
  s.grid.assign(mesh.grid_dims.begin(), mesh.grid_dims.end());
  s.vertices = static_cast<int64_t>(mesh.positions.size());
  (D == 3 ? s.triangles : s.tetrahedra) = static_cast<int64_t>(mesh.simplices.size());
  s.topology_dimension = D;
  return s;
}

// Turns the stats of a lift's tetrahedra (MakeExtractStats) into those of
// the interval volume of `isovalues` of a 3D volume, `volume` world units.
inline void SetIntervalStats(ExtractStats& s, const std::vector<double>& isovalues, double volume) {
  s.dimension = 3;
  s.grid.resize(3);
  s.isovalue = 0;
  s.isovalues = isovalues;
  s.interval_volume = volume;
}

}  // namespace ariso
