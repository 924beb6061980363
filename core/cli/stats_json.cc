#include "stats_json.h"

namespace ariso {

void WriteDistanceMembers(JsonWriter& j, const MeshDistance& d) {
  for (const auto& [name, s] :
       {std::pair{"reference_to_mesh", d.to_mesh}, std::pair{"mesh_to_reference", d.to_reference}}) {
    j.Key(name);
    j.BeginObject();
    j.Member("mean", s.mean);
    j.Member("p99", s.p99);
    j.Member("max", s.max);
    j.Member("samples", s.samples);
    j.EndObject();
  }
}

namespace {

void WriteTopology(JsonWriter& j, const MeshTopology& t, int dimension) {
  j.BeginObject();
  j.Member("components", t.components);
  j.Member("euler", t.euler);
  j.ArrayMember("euler_per_component", t.euler_per_component);
  j.Member("boundary_edges", t.boundary_faces);
  j.Member("border_boundary_edges", t.border_boundary_faces);
  j.Member("nonmanifold_edges", t.nonmanifold_faces);
  j.Member("orientation_consistent", t.orientation_consistent);
  if (dimension == 4) {
    j.Member("boundary_faces", t.boundary_faces);
    j.Member("border_boundary_faces", t.border_boundary_faces);
    j.Member("nonmanifold_faces", t.nonmanifold_faces);
  }
  j.Member("degenerate_simplices", t.degenerate_simplices);
  j.EndObject();
}

}  // namespace

std::string ExtractStatsJson(const ExtractStats& s) {
  JsonWriter j;
  j.BeginObject();
  j.Member("dimension", s.dimension);
  j.Member("mode", s.mode);
  if (s.isovalues.empty()) {
    j.Member("isovalue", s.isovalue);
  } else {
    j.ArrayMember("isovalues", s.isovalues);
  }
  j.ArrayMember("grid", s.grid);
  if (s.time) j.Member("time", *s.time);
  j.Member("vertices", s.vertices);
  j.Member("triangles", s.triangles);
  j.Member("tetrahedra", s.tetrahedra);
  if (s.interval_volume) j.Member("interval_volume", *s.interval_volume);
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
    j.Key("conform_rounds");
    j.BeginArray();
    for (const ConformRound& r : a.rounds) {
      j.BeginObject();
      j.Member("full", r.full);
      j.Member("boxes", r.boxes);
      j.Member("refined", r.refined);
      j.Member("seconds", r.seconds);
      j.EndObject();
    }
    j.EndArray();
  }
  if (s.bricks) {
    j.Key("bricks");
    j.BeginObject();
    j.Member("brick", s.bricks->brick);
    j.Member("bricks", s.bricks->bricks);
    j.Member("skipped", s.bricks->skipped);
    j.Member("seam_vertices", s.bricks->seam_vertices);
    j.EndObject();
  }
  if (s.topology) {
    j.Key("topology");
    WriteTopology(j, *s.topology, s.topology_dimension);
  }
  if (!s.slices.empty()) {
    j.Key("slices");
    j.BeginArray();
    for (const ExtractStats::Slice& slice : s.slices) {
      j.BeginObject();
      j.Member("time", slice.time);
      if (!slice.file.empty()) j.Member("file", slice.file);
      j.Member("vertices", slice.vertices);
      j.Member("triangles", slice.triangles);
      if (slice.topology) {
        j.Key("topology");
        WriteTopology(j, *slice.topology, 3);
      }
      j.Member("seconds", slice.seconds);
      j.EndObject();
    }
    j.EndArray();
  }
  if (s.error) {
    j.Key("error");
    j.BeginObject();
    WriteDistanceMembers(j, *s.error);
    j.EndObject();
  }
  if (s.draco) {
    j.Key("draco");
    j.BeginObject();
    j.Member("separated", s.draco->separated);
    j.Member("shared", s.draco->shared);
    j.EndObject();
  }
  if (s.work) {
    const WorkTerms& t = s.work->terms;
    j.Key("work");
    j.BeginObject();
    j.Member("estimate_bytes", s.work->bytes);
    if (s.work_peak_bytes) j.Member("peak_bytes", *s.work_peak_bytes);
    if (!s.work->kind.empty()) {
      j.Member("kind", s.work->kind);
      j.Key("terms");
      j.BeginObject();
      for (const auto& [name, value] : {std::pair{"vertices", t.vertices},
                                        {"active_cubes", t.active_cubes},
                                        {"rough_cubes_4", t.rough_cubes_4},
                                        {"rough_cubes_8", t.rough_cubes_8},
                                        {"iso_vertices", t.iso_vertices},
                                        {"iso_simplices", t.iso_simplices},
                                        {"roi_cubes", t.roi_cubes},
                                        {"cut_elements", t.cut_elements},
                                        {"edges", t.edges},
                                        {"tets", t.tets},
                                        {"slice_tets", t.slice_tets},
                                        {"lift_bytes", t.lift_bytes}}) {
        if (value != 0) j.Member(name, value);
      }
      j.EndObject();
    }
    j.EndObject();
  }
  if (s.band_sides) {
    j.Key("band_sides");
    j.BeginObject();
    j.Member("vertices", s.band_sides->vertices);
    j.Member("wrong", s.band_sides->wrong);
    j.Member("wrong_far", s.band_sides->wrong_far);
    j.Member("max_wrong_distance", s.band_sides->max_wrong_distance);
    j.EndObject();
  }
  j.Key("seconds");
  j.BeginObject();
  for (const auto& [stage, seconds] : s.seconds) j.Member(StageName(stage), seconds);
  j.EndObject();
  if (s.cache) {
    j.Key("cache");
    j.BeginObject();
    j.Member("flags", CacheUseName(s.cache->flags));
    j.Member("partition", CacheUseName(s.cache->partition));
    j.Member("mesh", CacheUseName(s.cache->mesh));
    j.Member("tetrahedra", CacheUseName(s.cache->tets));
    j.EndObject();
  }
  if (s.bytes) j.Member("bytes", *s.bytes);
  j.EndObject();
  return j.str() + "\n";
}

std::string VolumeFactsJson(const VolumeFacts& v) {
  JsonWriter j;
  j.BeginObject();
  if (!v.input.empty()) j.Member("input", v.input);
  if (!v.id.empty()) j.Member("id", v.id);
  j.Member("dimension", v.dimension);
  j.ArrayMember("grid", v.grid);
  j.Member("type", v.type);
  j.ArrayMember("spacing", v.spacing);
  j.ArrayMember("origin", v.origin);
  if (!v.index_to_world.empty()) j.ArrayMember("index_to_world", v.index_to_world);
  j.Member("min", v.min);
  j.Member("max", v.max);
  j.Member("non_finite", v.non_finite);
  j.Member("bytes", v.bytes);
  if (!v.id.empty()) {
    j.Member("description", v.description);
    if (v.default_isovalue) j.Member("default_isovalue", *v.default_isovalue);
    j.ArrayMember("histogram", v.histogram);
  }
  j.EndObject();
  return j.str() + "\n";
}

}  // namespace ariso
