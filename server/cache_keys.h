// The keys of the engine's caches (engine.h, docs/design.md §3): one struct per
// stage, holding every request field that changes that stage's value, and
// one encoder each (the string the StageCache files the value under).
//
//   FlagsKey      volume, band, cleanup                       → BandFlags
//   PartitionKey  + max_box, ratio, move rule, max error, ROI  → AdaptiveMesh
//   SurfaceKey    the partition (or the volume at full
//                 resolution, or an IntervalKey) + isovalue,
//                 normals                                      → TetSurface (4D, interval)
//   MeshKey       + analyze, Draco options (when Draco is
//                 sent), slice time                            → EncodedMesh
//
// A field missing from a key is a silent wrong cache hit, so
// tests/server/cache_keys_test.cc changes every ExtractRequest field in
// turn and checks which keys change. Fields in no key: `progress` (only
// what is streamed while computing). Cleanup below 2 vertices changes
// nothing and is keyed as 0; for an interval volume the isovalue is not
// used and not keyed.
//
//   const ExtractQuery& q = ...;
//   MeshKey key = MeshKeyOf<3>(q, options);   // options: ValidateRequest's
//   std::string k = key.Encode();
#pragma once

#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "ariso/base/band.h"
#include "ariso/base/box.h"
#include "ariso/base/move_rule.h"
#include "ariso/product/extract_query.h"
#include "ariso/product/product.h"
#include "stage_cache.h"

namespace ariso::server {

struct FlagsKey {
  std::string volume_id;
  Band band;
  int64_t cleanup = 0;
  std::string Encode() const;
};

template <int D>
struct PartitionKey {
  FlagsKey flags;
  int max_box = 0;
  int ratio = 0;
  MoveRule move_rule = MoveRule::kChecked;
  double max_error = 0;
  std::optional<Box<D>> roi;
  std::string Encode() const;
};

// An interval volume's source: its isovalues and the request's adaptive
// options as given (the lift's flags and partition are not cached).
struct IntervalKey {
  std::string volume_id;
  std::vector<double> isovalues;
  bool full = false;
  std::optional<Band> band;
  int64_t min_component = 0;  // 0 for none (as FlagsKey::cleanup)
  int max_box = 0;
  int ratio = 0;
  MoveRule move_rule = MoveRule::kChecked;
  double max_error = 0;
  std::vector<int64_t> roi_lo, roi_hi;
  std::string Encode() const;
};

// What the surface is extracted from: the volume at full resolution (its
// id), a partition, or an interval volume's lift.
template <int D>
struct SurfaceKey {
  std::variant<std::string, PartitionKey<D>, IntervalKey> source;
  double isovalue = 0;  // not used for an interval volume
  bool normals = false;
  std::string Encode() const;
};

template <int D>
struct MeshKey {
  SurfaceKey<D> surface;
  bool analyze = false;
  std::optional<DracoOptions> draco;  // when the mesh is sent as Draco
  bool glb = false;                   // ... inside a glTF binary
  std::optional<double> time;
  bool boundary = false;  // an interval volume's boundary surface
  std::string Encode() const;
};

struct EncodedMesh;  // engine.h

// The cache each key files its stage's value in (stage_cache.h).
template <class T>
constexpr bool kIsBandFlags = std::is_same_v<T, BandFlags<3>> || std::is_same_v<T, BandFlags<4>>;
template <>
struct CacheEntry<FlagsKey> {
  static constexpr CacheKind kind = CacheKind::kFlags;
  template <class T>
  static constexpr bool holds = kIsBandFlags<T>;
};
template <int D>
struct CacheEntry<PartitionKey<D>> {
  static constexpr CacheKind kind = CacheKind::kPartition;
  template <class T>
  static constexpr bool holds = std::is_same_v<T, AdaptiveMesh<D>>;
};
template <int D>
struct CacheEntry<SurfaceKey<D>> {  // only tetrahedral surfaces are kept
  static constexpr CacheKind kind = CacheKind::kTets;
  template <class T>
  static constexpr bool holds = std::is_same_v<T, TetSurface>;
};
template <int D>
struct CacheEntry<MeshKey<D>> {
  static constexpr CacheKind kind = CacheKind::kMesh;
  template <class T>
  static constexpr bool holds = std::is_same_v<T, EncodedMesh>;
};

// The keys of a query's stages; no flags or partition at full resolution
// or for an interval volume. `options` are ValidateRequest's (adaptive).
FlagsKey FlagsKeyOf(const std::string& volume_id, const IsosurfaceRequest& request);
template <int D>
PartitionKey<D> PartitionKeyOf(const std::string& volume_id, const IsosurfaceRequest& request,
                               const PartitionOptions<D>& options);
template <int D>
SurfaceKey<D> SurfaceKeyOf(const ExtractQuery& query, const PartitionOptions<D>& options);
template <int D>
MeshKey<D> MeshKeyOf(const ExtractQuery& query, const PartitionOptions<D>& options);

}  // namespace ariso::server
