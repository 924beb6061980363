#include "header_proto.h"

#include <algorithm>
#include <cstdint>

namespace ariso {

v1::CacheResult ToProto(CacheUse use) {
  switch (use) {
    case CacheUse::kNotUsed: return v1::CACHE_RESULT_NOT_USED;
    case CacheUse::kHit: return v1::CACHE_RESULT_HIT;
    case CacheUse::kMiss: return v1::CACHE_RESULT_MISS;
  }
  return v1::CACHE_RESULT_UNSPECIFIED;
}

CacheUse FromProto(v1::CacheResult result) {
  return result == v1::CACHE_RESULT_HIT    ? CacheUse::kHit
         : result == v1::CACHE_RESULT_MISS ? CacheUse::kMiss
                                           : CacheUse::kNotUsed;
}

void ToProto(const CacheReport& r, v1::CacheUse* out) {
  out->set_flags(ToProto(r.flags));
  out->set_partition(ToProto(r.partition));
  out->set_mesh(ToProto(r.mesh));
  out->set_tetrahedra(ToProto(r.tets));
}

CacheReport FromProto(const v1::CacheUse& c) {
  return {.flags = FromProto(c.flags()),
          .partition = FromProto(c.partition()),
          .mesh = FromProto(c.mesh()),
          .tets = FromProto(c.tetrahedra())};
}

void ToProto(const AdaptiveCounts& a, v1::AdaptiveCounts* out) {
  out->mutable_band()->set_lo(a.band.lo);
  out->mutable_band()->set_hi(a.band.hi);
  out->set_min_component(static_cast<uint64_t>(a.min_component));
  out->set_max_box(static_cast<uint32_t>(a.max_box));
  out->set_ratio(static_cast<uint32_t>(a.ratio));
  out->set_cleanup_vertices(a.overlay_vertices);
  out->set_boxes(a.boxes);
  out->set_balanced_boxes(a.balanced_boxes);
  out->set_elements(a.elements);
  out->set_all_elements(a.all_elements);
  out->set_hanging_moved(a.hanging_moved);
  out->set_refinements(a.refinements);
}

void ToProto(const StageSeconds& seconds, google::protobuf::RepeatedPtrField<v1::StageTime>* out) {
  for (const auto& [stage, s] : seconds) {
    v1::StageTime* t = out->Add();
    t->set_stage(std::string(StageName(stage)));
    t->set_seconds(s);
  }
}

void ToProto(const WorkEstimate& w, v1::WorkEstimate* out) {
  const WorkTerms& t = w.terms;
  const auto u = [](int64_t v) { return static_cast<uint64_t>(std::max<int64_t>(v, 0)); };
  out->set_bytes(u(w.bytes));
  out->set_kind(w.kind);
  out->set_vertices(u(t.vertices));
  out->set_active_cubes(u(t.active_cubes));
  out->set_rough_cubes_4(u(t.rough_cubes_4));
  out->set_rough_cubes_8(u(t.rough_cubes_8));
  out->set_iso_vertices(u(t.iso_vertices));
  out->set_iso_simplices(u(t.iso_simplices));
  out->set_roi_cubes(u(t.roi_cubes));
  out->set_cut_elements(u(t.cut_elements));
  out->set_edges(u(t.edges));
  out->set_tets(u(t.tets));
  out->set_slice_tets(u(t.slice_tets));
  out->set_lift_bytes(u(t.lift_bytes));
}

WorkEstimate FromProto(const v1::WorkEstimate& w) {
  const auto i = [](uint64_t v) { return static_cast<int64_t>(std::min<uint64_t>(v, INT64_MAX)); };
  WorkEstimate out;
  out.bytes = i(w.bytes());
  out.kind = w.kind();
  WorkTerms& t = out.terms;
  t.vertices = i(w.vertices());
  t.active_cubes = i(w.active_cubes());
  t.rough_cubes_4 = i(w.rough_cubes_4());
  t.rough_cubes_8 = i(w.rough_cubes_8());
  t.iso_vertices = i(w.iso_vertices());
  t.iso_simplices = i(w.iso_simplices());
  t.roi_cubes = i(w.roi_cubes());
  t.cut_elements = i(w.cut_elements());
  t.edges = i(w.edges());
  t.tets = i(w.tets());
  t.slice_tets = i(w.slice_tets());
  t.lift_bytes = i(w.lift_bytes());
  return out;
}

void ToProto(const ExtractStats& s, v1::ExtractHeader* h) {
  h->set_dimension(static_cast<uint32_t>(s.dimension));
  h->set_mode(s.mode);
  h->set_isovalue(s.isovalue);
  for (int64_t d : s.grid) h->add_grid(d);
  h->set_vertices(s.vertices);
  h->set_triangles(s.triangles);
  h->set_tetrahedra(s.tetrahedra);
  if (s.adaptive) ToProto(*s.adaptive, h->mutable_adaptive());
  if (s.topology) {
    const MeshTopology& t = *s.topology;
    v1::Topology* out = h->mutable_topology();
    out->set_components(t.components);
    out->set_euler(t.euler);
    for (int64_t e : t.euler_per_component) out->add_euler_per_component(e);
    out->set_boundary_edges(t.boundary_faces);
    out->set_border_boundary_edges(t.border_boundary_faces);
    out->set_nonmanifold_edges(t.nonmanifold_faces);
    out->set_orientation_consistent(t.orientation_consistent);
    out->set_degenerate_simplices(t.degenerate_simplices);
  }
  ToProto(s.seconds, h->mutable_seconds());
  if (s.cache) ToProto(*s.cache, h->mutable_cache());
  if (s.bytes) h->set_bytes(static_cast<uint64_t>(*s.bytes));
  if (s.time) h->set_time(*s.time);
  for (double v : s.isovalues) h->add_interval_isovalues(v);
  if (s.interval_volume) h->set_interval_volume(*s.interval_volume);
  if (s.draco) {
    h->set_draco_separated_points(static_cast<uint64_t>(s.draco->separated));
    h->set_draco_shared_points(static_cast<uint64_t>(s.draco->shared));
  }
  if (s.work) ToProto(*s.work, h->mutable_work());
}

ExtractStats FromProto(const v1::ExtractHeader& h) {
  ExtractStats s;
  s.dimension = static_cast<int>(h.dimension());
  s.mode = h.mode();
  s.isovalue = h.isovalue();
  s.grid.assign(h.grid().begin(), h.grid().end());
  s.vertices = h.vertices();
  s.triangles = h.triangles();
  s.tetrahedra = h.tetrahedra();
  // The topology describes the tetrahedra when they are what was sent, else
  // the triangles (a 3D surface or a slice).
  s.topology_dimension = h.encoding() == v1::MESH_ENCODING_ARISO_TET ? 4 : 3;
  if (h.has_time()) s.time = h.time();
  s.isovalues.assign(h.interval_isovalues().begin(), h.interval_isovalues().end());
  if (h.has_interval_volume()) s.interval_volume = h.interval_volume();
  if (h.encoding() == v1::MESH_ENCODING_DRACO) {
    s.draco = DracoReport{.separated = static_cast<int64_t>(h.draco_separated_points()),
                          .shared = static_cast<int64_t>(h.draco_shared_points())};
  }
  if (h.has_adaptive()) {
    const v1::AdaptiveCounts& a = h.adaptive();
    AdaptiveCounts& c = s.adaptive.emplace();
    c.band = {a.band().lo(), a.band().hi()};
    c.min_component = static_cast<int64_t>(a.min_component());
    c.max_box = static_cast<int>(a.max_box());
    c.ratio = static_cast<int>(a.ratio());
    c.overlay_vertices = a.cleanup_vertices();
    c.boxes = a.boxes();
    c.balanced_boxes = a.balanced_boxes();
    c.elements = a.elements();
    c.all_elements = a.all_elements();
    c.hanging_moved = a.hanging_moved();
    c.refinements = a.refinements();
  }
  if (h.has_topology()) {
    const v1::Topology& t = h.topology();
    MeshTopology& m = s.topology.emplace();
    m.components = t.components();
    m.euler = t.euler();
    m.euler_per_component.assign(t.euler_per_component().begin(), t.euler_per_component().end());
    m.boundary_faces = t.boundary_edges();
    m.border_boundary_faces = t.border_boundary_edges();
    m.nonmanifold_faces = t.nonmanifold_edges();
    m.orientation_consistent = t.orientation_consistent();
    m.degenerate_simplices = t.degenerate_simplices();
  }
  for (const v1::StageTime& t : h.seconds()) {
    if (const std::optional<Stage> stage = StageOf(t.stage())) s.seconds.emplace_back(*stage, t.seconds());
  }
  if (h.has_work()) s.work = FromProto(h.work());
  s.cache = FromProto(h.cache());
  s.bytes = static_cast<int64_t>(h.bytes());
  return s;
}

}  // namespace ariso
