// The caches' keys (cache_keys.h): every ExtractRequest field, changed in
// turn, changes exactly the keys of the stages whose value it changes. A
// new field fails here until it is given a row: a field forgotten in a key
// would be a silent wrong cache hit.
#include "cache_keys.h"

#include <functional>
#include <map>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "request_proto.h"

namespace ariso::server {
namespace {

// The encoded keys of a request's stages (no flags or partition at full
// resolution or for an interval volume).
struct Keys {
  std::optional<std::string> flags, partition;
  std::string surface, mesh;
};

template <int D>
Keys KeysOf(const v1::ExtractRequest& request) {
  const absl::StatusOr<ExtractQuery> q = FromProto(request);
  EXPECT_TRUE(q.ok()) << q.status();
  if (!q.ok()) return {};
  const absl::StatusOr<PartitionOptions<D>> options = PartitionOptionsOf<D>(q->request);
  EXPECT_TRUE(options.ok()) << options.status();
  if (!options.ok()) return {};
  Keys keys;
  if (!q->request.full && q->interval_isovalues.empty()) {
    const PartitionKey<D> partition = PartitionKeyOf(q->volume_id, q->request, *options);
    keys.flags = partition.flags.Encode();
    keys.partition = partition.Encode();
  }
  const MeshKey<D> mesh = MeshKeyOf(*q, *options);
  keys.surface = mesh.surface.Encode();
  keys.mesh = mesh.Encode();
  return keys;
}

// Which keys differ, as "flags partition surface mesh" (those that do).
std::string Changed(const Keys& a, const Keys& b) {
  std::string out;
  const auto add = [&](bool changed, const char* name) {
    if (changed) out += out.empty() ? name : std::string(" ") + name;
  };
  add(a.flags != b.flags, "flags");
  add(a.partition != b.partition, "partition");
  add(a.surface != b.surface, "surface");
  add(a.mesh != b.mesh, "mesh");
  return out.empty() ? "none" : out;
}

// An adaptive 3D request with every optional part set.
v1::ExtractRequest Base() {
  v1::ExtractRequest r;
  r.set_volume_id("head");
  r.set_isovalue(10.5);
  r.mutable_band()->set_lo(10);
  r.mutable_band()->set_hi(20);
  for (int a = 0; a < 3; ++a) {
    r.mutable_roi()->add_lo(1);
    r.mutable_roi()->add_hi(5);
  }
  r.set_max_box(8);
  r.set_ratio(4);
  r.set_min_component(5);
  r.set_draco_position_bits(14);
  r.set_draco_speed(5);
  return r;
}

// The same request asking for the interval volume between 5 and 15 (its
// surface is keyed by an IntervalKey, with no flags or partition key).
v1::ExtractRequest IntervalBase() {
  v1::ExtractRequest r = Base();
  r.add_interval_isovalues(5);
  r.add_interval_isovalues(15);
  return r;
}

struct Row {
  std::function<void(v1::ExtractRequest&)> change;
  std::string changes;           // as Changed() prints them
  std::string interval_changes;  // the same, changed in IntervalBase()
};

const std::map<std::string, Row>& Rows() {
  static const auto* rows = new std::map<std::string, Row>{
      {"volume_id", {[](auto& r) { r.set_volume_id("walnut"); }, "flags partition surface mesh", "surface mesh"}},
      {"isovalue", {[](auto& r) { r.set_isovalue(12.5); }, "surface mesh", "none"}},  // inside the band
      {"full", {[](auto& r) { r.set_full(true); }, "flags partition surface mesh", "surface mesh"}},
      {"band", {[](auto& r) { r.mutable_band()->set_lo(5); }, "flags partition surface mesh", "surface mesh"}},
      {"roi", {[](auto& r) { r.mutable_roi()->set_hi(0, 6); }, "partition surface mesh", "surface mesh"}},
      {"max_box", {[](auto& r) { r.set_max_box(4); }, "partition surface mesh", "surface mesh"}},
      {"ratio", {[](auto& r) { r.set_ratio(2); }, "partition surface mesh", "surface mesh"}},
      {"min_component", {[](auto& r) { r.set_min_component(7); }, "flags partition surface mesh", "surface mesh"}},
      {"normals", {[](auto& r) { r.set_normals(true); }, "surface mesh", "surface mesh"}},
      {"draco_position_bits", {[](auto& r) { r.set_draco_position_bits(11); }, "mesh", "none"}},
      {"draco_speed", {[](auto& r) { r.set_draco_speed(7); }, "mesh", "none"}},
      {"draco_parts", {[](auto& r) { r.set_draco_parts(4); }, "mesh", "none"}},
      {"analyze", {[](auto& r) { r.set_analyze(true); }, "mesh", "mesh"}},
      {"time", {[](auto& r) { r.set_time(0.5); }, "mesh", "mesh"}},
      {"interval_isovalues",
       {[](auto& r) {
          if (r.interval_isovalues_size() == 0) {
            r.add_interval_isovalues(5);
            r.add_interval_isovalues(15);
          } else {
            r.set_interval_isovalues(1, 16);
          }
        },
        "flags partition surface mesh", "surface mesh"}},
      // Only what is streamed while computing, not the result.
      {"progress", {[](auto& r) { r.set_progress(true); }, "none", "none"}},
      {"move_rule", {[](auto& r) { r.set_move_rule(v1::MOVE_RULE_STRICT); }, "partition surface mesh", "surface mesh"}},
      {"max_error", {[](auto& r) { r.set_max_error(1); }, "partition surface mesh", "surface mesh"}},
      {"interval_boundary", {[](auto& r) { r.set_interval_boundary(true); }, "mesh", "mesh"}},
      {"glb", {[](auto& r) { r.set_glb(true); }, "mesh", "none"}},  // tetrahedra go out as .tet
  };
  return *rows;
}

TEST(CacheKeys, EveryRequestFieldChangesTheKeysOfTheStagesItChanges) {
  const Keys base = KeysOf<3>(Base()), interval = KeysOf<3>(IntervalBase());
  const google::protobuf::Descriptor* descriptor = v1::ExtractRequest::descriptor();
  for (int i = 0; i < descriptor->field_count(); ++i) {
    const std::string name(descriptor->field(i)->name());
    const auto row = Rows().find(name);
    if (row == Rows().end()) {
      ADD_FAILURE() << "ExtractRequest." << name << " has no row here: put it in the keys of the stages it "
                    << "changes (cache_keys.h) or say there why it changes nothing, then add its row";
      continue;
    }
    v1::ExtractRequest changed = Base();
    row->second.change(changed);
    EXPECT_EQ(Changed(base, KeysOf<3>(changed)), row->second.changes) << name;
    v1::ExtractRequest changed_interval = IntervalBase();
    row->second.change(changed_interval);
    EXPECT_EQ(Changed(interval, KeysOf<3>(changed_interval)), row->second.interval_changes) << name << ", interval";
  }
  EXPECT_EQ(Rows().size(), static_cast<size_t>(descriptor->field_count())) << "rows for fields that are gone";
}

// A value goes only under its own stage's key (stage_cache.h's CacheEntry).
static_assert(CacheKeyOf<FlagsKey, BandFlags<3>> && CacheKeyOf<FlagsKey, BandFlags<4>>);
static_assert(CacheKeyOf<PartitionKey<3>, AdaptiveMesh<3>> && CacheKeyOf<PartitionKey<4>, AdaptiveMesh<4>>);
static_assert(CacheKeyOf<SurfaceKey<3>, TetSurface> && CacheKeyOf<MeshKey<4>, EncodedMesh>);
static_assert(!CacheKeyOf<FlagsKey, AdaptiveMesh<3>> && !CacheKeyOf<PartitionKey<3>, BandFlags<3>>);
static_assert(!CacheKeyOf<PartitionKey<3>, AdaptiveMesh<4>> && !CacheKeyOf<MeshKey<3>, TetSurface>);
static_assert(!CacheKeyOf<SurfaceKey<4>, EncodedMesh> && !CacheKeyOf<std::string, EncodedMesh>);

TEST(CacheKeys, CleanupBelowTwoVerticesIsNoCleanup) {
  v1::ExtractRequest none = Base(), one = Base();
  none.set_min_component(0);
  one.set_min_component(1);
  EXPECT_EQ(Changed(KeysOf<3>(none), KeysOf<3>(one)), "none");
  none = IntervalBase();
  one = IntervalBase();
  none.set_min_component(0);
  one.set_min_component(1);
  EXPECT_EQ(Changed(KeysOf<3>(none), KeysOf<3>(one)), "none") << "interval";
}

TEST(CacheKeys, DracoOptionsCountOnlyWhenDracoIsSent) {
  // 4D: the tetrahedra go out as .tet unless a time slice is asked for.
  const auto four_d = [] {
    v1::ExtractRequest r = Base();
    r.mutable_roi()->add_lo(0);
    r.mutable_roi()->add_hi(2);
    return r;
  };
  v1::ExtractRequest a = four_d(), b = four_d();
  b.set_draco_position_bits(11);
  EXPECT_EQ(Changed(KeysOf<4>(a), KeysOf<4>(b)), "none");
  a.set_time(1);
  b.set_time(1);
  EXPECT_EQ(Changed(KeysOf<4>(a), KeysOf<4>(b)), "mesh");
  // A 3D interval volume likewise.
  v1::ExtractRequest c = Base(), d = Base();
  for (auto* r : {&c, &d}) {
    r->add_interval_isovalues(5);
    r->add_interval_isovalues(15);
  }
  d.set_draco_speed(9);
  EXPECT_EQ(Changed(KeysOf<3>(c), KeysOf<3>(d)), "none");
  // Its boundary is sent as Draco.
  c.set_interval_boundary(true);
  d.set_interval_boundary(true);
  EXPECT_EQ(Changed(KeysOf<3>(c), KeysOf<3>(d)), "mesh");
  // Its isovalue is not used.
  d = c;
  d.set_isovalue(99);
  EXPECT_EQ(Changed(KeysOf<3>(c), KeysOf<3>(d)), "none");
}

}  // namespace
}  // namespace ariso::server
