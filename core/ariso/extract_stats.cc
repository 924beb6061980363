#include "ariso/extract_stats.h"

#include "ariso/json.h"

namespace ariso {

void WriteDistanceMembers(JsonWriter& j, const MeshDistance& d) {
  for (const auto& [name, s] : {std::pair{"reference_to_mesh", d.to_mesh}, std::pair{"mesh_to_reference", d.to_reference}}) {
    j.Key(name);
    j.BeginObject();
    j.Member("mean", s.mean);
    j.Member("p99", s.p99);
    j.Member("max", s.max);
    j.Member("samples", s.samples);
    j.EndObject();
  }
}

std::string ExtractStatsJson(const ExtractStats& s) {
  JsonWriter j;
  j.BeginObject();
  j.Member("dimension", s.dimension);
  j.Member("mode", s.mode);
  j.Member("isovalue", s.isovalue);
  j.ArrayMember("grid", s.grid);
  j.Member("vertices", s.vertices);
  j.Member("triangles", s.dimension == 3 ? s.simplices : 0);
  j.Member("tetrahedra", s.dimension == 4 ? s.simplices : 0);
  if (s.adaptive) {
    const AdaptiveCounts& a = *s.adaptive;
    j.ArrayMember("band", std::vector<double>{a.band.lo, a.band.hi});
    j.Member("min_component", a.min_component);
    j.Member("max_box", a.max_box);
    j.Member("ratio", a.ratio);
    j.Member("cleanup_vertices", a.overlay_vertices);
    j.Member("boxes", a.boxes);
    j.Member("balanced_boxes", a.balanced_boxes);
    j.Member("elements", a.elements);
    j.Member("all_elements", a.all_elements);
    j.Member("hanging_moved", a.hanging_moved);
    j.Member("refinements", a.refinements);
  }
  if (s.topology) {
    const MeshTopology& t = *s.topology;
    j.Key("topology");
    j.BeginObject();
    j.Member("components", t.components);
    j.Member("euler", t.euler);
    j.ArrayMember("euler_per_component", t.euler_per_component);
    j.Member("boundary_edges", t.boundary_faces);
    j.Member("border_boundary_edges", t.border_boundary_faces);
    j.Member("nonmanifold_edges", t.nonmanifold_faces);
    j.Member("orientation_consistent", t.orientation_consistent);
    if (s.dimension == 4) {
      j.Member("boundary_faces", t.boundary_faces);
      j.Member("border_boundary_faces", t.border_boundary_faces);
      j.Member("nonmanifold_faces", t.nonmanifold_faces);
    }
    j.Member("degenerate_simplices", t.degenerate_simplices);
    j.EndObject();
  }
  if (s.error) {
    j.Key("error");
    j.BeginObject();
    WriteDistanceMembers(j, *s.error);
    j.EndObject();
  }
  j.Key("seconds");
  j.BeginObject();
  for (const auto& [stage, seconds] : s.seconds) j.Member(stage, seconds);
  j.EndObject();
  if (!s.cache.empty()) {
    j.Key("cache");
    j.BeginObject();
    for (const auto& [name, use] : s.cache) j.Member(name, use);
    j.EndObject();
  }
  if (s.bytes) j.Member("bytes", *s.bytes);
  j.EndObject();
  return j.str() + "\n";
}

}  // namespace ariso
