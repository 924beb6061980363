#include "ariso/extract_stats.h"

#include "ariso/json.h"

namespace ariso {

std::string ExtractStatsJson(const ExtractStats& s) {
  JsonWriter j;
  j.BeginObject();
  j.Key("dimension");
  j.Int(s.dimension);
  j.Key("mode");
  j.String(s.mode);
  j.Key("isovalue");
  j.Double(s.isovalue);
  j.Key("grid");
  j.BeginArray();
  for (int64_t n : s.grid) j.Int(n);
  j.EndArray();
  j.Key("vertices");
  j.Int(s.vertices);
  j.Key("triangles");
  j.Int(s.dimension == 3 ? s.simplices : 0);
  j.Key("tetrahedra");
  j.Int(s.dimension == 4 ? s.simplices : 0);
  if (s.topology) {
    const MeshTopology& t = *s.topology;
    j.Key("topology");
    j.BeginObject();
    j.Key("components");
    j.Int(t.components);
    j.Key("euler");
    j.Int(t.euler);
    j.Key("euler_per_component");
    j.BeginArray();
    for (int64_t e : t.euler_per_component) j.Int(e);
    j.EndArray();
    j.Key("boundary_edges");
    j.Int(t.boundary_faces);
    j.Key("border_boundary_edges");
    j.Int(t.border_boundary_faces);
    j.Key("nonmanifold_edges");
    j.Int(t.nonmanifold_faces);
    j.Key("orientation_consistent");
    j.Bool(t.orientation_consistent);
    if (s.dimension == 4) {
      j.Key("boundary_faces");
      j.Int(t.boundary_faces);
      j.Key("border_boundary_faces");
      j.Int(t.border_boundary_faces);
      j.Key("nonmanifold_faces");
      j.Int(t.nonmanifold_faces);
    }
    j.Key("degenerate_simplices");
    j.Int(t.degenerate_simplices);
    j.EndObject();
  }
  j.Key("seconds");
  j.BeginObject();
  for (const auto& [stage, seconds] : s.seconds) {
    j.Key(stage);
    j.Double(seconds);
  }
  j.EndObject();
  j.EndObject();
  return j.str() + "\n";
}

}  // namespace ariso
