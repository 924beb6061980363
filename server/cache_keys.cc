#include "cache_keys.h"

#include <bit>

#include "absl/strings/str_cat.h"

namespace ariso::server {
namespace {

// Doubles by their bits: equal keys mean equal requests.
std::string Bits(double v) { return absl::StrCat(absl::Hex(std::bit_cast<uint64_t>(v))); }

template <class T>
struct Encoder {
  std::string operator()(const std::string& volume_id) const { return absl::StrCat(volume_id, "|full"); }
  std::string operator()(const T& key) const { return key.Encode(); }
  std::string operator()(const IntervalKey& key) const { return key.Encode(); }
};

}  // namespace

std::string FlagsKey::Encode() const {
  return absl::StrCat(volume_id, "|band ", Bits(band.lo), " ", Bits(band.hi), "|cleanup ", cleanup);
}

template <int D>
std::string PartitionKey<D>::Encode() const {
  std::string key = absl::StrCat(flags.Encode(), "|box ", max_box, "|ratio ", ratio, "|moves ",
                                 static_cast<int>(move_rule), "|error ", Bits(max_error));
  if (roi) {
    absl::StrAppend(&key, "|roi");
    for (int a = 0; a < D; ++a) absl::StrAppend(&key, " ", roi->lo[a], ",", roi->hi[a]);
  }
  return key;
}

std::string IntervalKey::Encode() const {
  std::string key = absl::StrCat(volume_id, "|interval");
  for (double s : isovalues) absl::StrAppend(&key, " ", Bits(s));
  absl::StrAppend(&key, "|full ", full, "|band ", band ? Bits(band->lo) + " " + Bits(band->hi) : "-", "|cleanup ",
                  min_component, "|box ", max_box, "|ratio ", ratio, "|moves ", static_cast<int>(move_rule), "|error ",
                  Bits(max_error), "|roi");
  for (int64_t v : roi_lo) absl::StrAppend(&key, " ", v);
  for (int64_t v : roi_hi) absl::StrAppend(&key, " ", v);
  return key;
}

template <int D>
std::string SurfaceKey<D>::Encode() const {
  std::string key = std::visit(Encoder<PartitionKey<D>>{}, source);
  if (!std::holds_alternative<IntervalKey>(source)) absl::StrAppend(&key, "|iso ", Bits(isovalue));
  absl::StrAppend(&key, "|normals ", normals);
  return key;
}

template <int D>
std::string MeshKey<D>::Encode() const {
  std::string key = absl::StrCat(surface.Encode(), "|analyze ", analyze);
  if (draco) absl::StrAppend(&key, "|draco ", draco->position_bits, " ", draco->speed, " ", draco->parts);
  if (glb) absl::StrAppend(&key, "|glb");
  if (time) absl::StrAppend(&key, "|time ", Bits(*time));
  if (boundary) absl::StrAppend(&key, "|boundary");
  return key;
}

FlagsKey FlagsKeyOf(const std::string& volume_id, const IsosurfaceRequest& r) {
  return {.volume_id = volume_id,
          .band = r.band.value_or(Band::Of(r.isovalue)),
          .cleanup = r.min_component < 2 ? 0 : r.min_component};
}

template <int D>
PartitionKey<D> PartitionKeyOf(const std::string& volume_id, const IsosurfaceRequest& r, const PartitionOptions<D>& o) {
  return {.flags = FlagsKeyOf(volume_id, r),
          .max_box = o.max_box,
          .ratio = o.ratio,
          .move_rule = o.move_rule,
          .max_error = o.max_error,
          .roi = o.roi};
}

template <int D>
SurfaceKey<D> SurfaceKeyOf(const ExtractQuery& q, const PartitionOptions<D>& options) {
  const IsosurfaceRequest& r = q.request;
  SurfaceKey<D> key;
  key.isovalue = r.isovalue;
  key.normals = r.normals;
  if (!q.interval_isovalues.empty()) {
    key.source = IntervalKey{.volume_id = q.volume_id,
                             .isovalues = q.interval_isovalues,
                             .full = r.full,
                             .band = r.band,
                             .min_component = FlagsKeyOf(q.volume_id, r).cleanup,
                             .max_box = r.max_box,
                             .ratio = r.ratio,
                             .move_rule = r.move_rule,
                             .max_error = r.max_error,
                             .roi_lo = r.roi_lo,
                             .roi_hi = r.roi_hi};
  } else if (r.full) {
    key.source = q.volume_id;
  } else {
    key.source = PartitionKeyOf(q.volume_id, r, options);
  }
  return key;
}

template <int D>
MeshKey<D> MeshKeyOf(const ExtractQuery& q, const PartitionOptions<D>& options) {
  MeshKey<D> key;
  key.surface = SurfaceKeyOf(q, options);
  key.analyze = q.analyze;
  key.time = q.time;
  key.boundary = q.boundary;
  const bool tetrahedra = D == 4 || !q.interval_isovalues.empty();  // sent as .tet unless sliced or bounded
  if (!tetrahedra || q.time || q.boundary) {
    key.draco = q.draco;
    key.glb = q.glb;
  }
  return key;
}

#define ARISO_INSTANTIATE(D)                                                               \
  template struct PartitionKey<D>;                                                         \
  template struct SurfaceKey<D>;                                                           \
  template struct MeshKey<D>;                                                              \
  template PartitionKey<D> PartitionKeyOf<D>(const std::string&, const IsosurfaceRequest&, \
                                             const PartitionOptions<D>&);                  \
  template SurfaceKey<D> SurfaceKeyOf<D>(const ExtractQuery&, const PartitionOptions<D>&); \
  template MeshKey<D> MeshKeyOf<D>(const ExtractQuery&, const PartitionOptions<D>&);
ARISO_INSTANTIATE(3)
ARISO_INSTANTIATE(4)
#undef ARISO_INSTANTIATE

}  // namespace ariso::server
