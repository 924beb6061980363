#include "request_proto.h"

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"
#include "move_rule_proto.h"

namespace ariso {
namespace {

// The partition fields shared by Extract and Prepare.
absl::Status FillPartitionRequest(bool has_band, const v1::Band& band, bool has_roi, const v1::Roi& roi,
                                  uint32_t max_box, uint32_t ratio, uint64_t min_component, v1::MoveRule move_rule,
                                  double max_error, IsosurfaceRequest* r) {
  if (has_band) r->band = Band{band.lo(), band.hi()};
  if (has_roi) {
    if (roi.lo_size() == 0 || roi.lo_size() != roi.hi_size()) {
      return absl::InvalidArgumentError("the ROI needs lo and hi with one coordinate per axis each");
    }
    r->roi_lo.assign(roi.lo().begin(), roi.lo().end());
    r->roi_hi.assign(roi.hi().begin(), roi.hi().end());
  }
  // Bounded before the conversions to int (CheckPartitionOptions checks the rest).
  if (max_box > 1024) return absl::InvalidArgumentError(absl::StrCat("max_box ", max_box, " is too large"));
  if (ratio > (1u << 20)) return absl::InvalidArgumentError(absl::StrCat("ratio ", ratio, " is above 2^20"));
  if (min_component > (uint64_t{1} << 40)) {
    return absl::InvalidArgumentError(absl::StrCat("min_component ", min_component, " is above 2^40"));
  }
  r->max_box = max_box == 0 ? 8 : static_cast<int>(max_box);
  r->ratio = ratio == 0 ? 4 : static_cast<int>(ratio);
  r->min_component = static_cast<int64_t>(min_component);
  r->max_error = max_error;  // checked with the partition options
  const std::optional<MoveRule> rule = MoveRuleFromProto(move_rule);
  if (!rule) return absl::InvalidArgumentError(absl::StrCat("move_rule ", static_cast<int>(move_rule), " is unknown"));
  r->move_rule = *rule;
  return absl::OkStatus();
}

// The isovalue and the partition fields, which ExtractRequest and
// PrepareRequest share (FillPartitionRequest's inverse).
template <class Proto>
void FillPartitionProto(const IsosurfaceRequest& r, Proto* p) {
  p->set_isovalue(r.isovalue);
  if (r.band) {
    p->mutable_band()->set_lo(r.band->lo);
    p->mutable_band()->set_hi(r.band->hi);
  }
  if (!r.roi_lo.empty() || !r.roi_hi.empty()) {
    for (int64_t v : r.roi_lo) p->mutable_roi()->add_lo(v);
    for (int64_t v : r.roi_hi) p->mutable_roi()->add_hi(v);
  }
  p->set_max_box(static_cast<uint32_t>(r.max_box));
  p->set_ratio(static_cast<uint32_t>(r.ratio));
  p->set_min_component(static_cast<uint64_t>(r.min_component));
  p->set_move_rule(MoveRuleToProto(r.move_rule));
  p->set_max_error(r.max_error);
}

}  // namespace

absl::StatusOr<ExtractQuery> FromProto(const v1::ExtractRequest& p) {
  ExtractQuery q;
  q.volume_id = p.volume_id();
  q.request.isovalue = p.isovalue();
  q.request.full = p.full();
  q.request.normals = p.normals();
  if (absl::Status s = FillPartitionRequest(p.has_band(), p.band(), p.has_roi(), p.roi(), p.max_box(), p.ratio(),
                                            p.min_component(), p.move_rule(), p.max_error(), &q.request);
      !s.ok()) {
    return s;
  }
  if (p.draco_position_bits() > 30) {
    return absl::InvalidArgumentError(absl::StrCat("draco_position_bits ", p.draco_position_bits(), " must be 1..30"));
  }
  if (p.draco_position_bits() != 0) q.draco.position_bits = static_cast<int>(p.draco_position_bits());
  if (p.has_draco_speed()) {
    if (p.draco_speed() > 10) return absl::InvalidArgumentError("draco_speed must be 0..10");
    q.draco.speed = static_cast<int>(p.draco_speed());
  }
  if (p.draco_parts() > static_cast<uint32_t>(kMaxDracoParts)) {
    return absl::InvalidArgumentError(absl::StrCat("draco_parts ", p.draco_parts(), " must be 0..", kMaxDracoParts));
  }
  if (p.draco_parts() != 0) q.draco.parts = static_cast<int>(p.draco_parts());
  q.analyze = p.analyze();
  if (p.has_time()) q.time = p.time();
  q.interval_isovalues.assign(p.interval_isovalues().begin(), p.interval_isovalues().end());
  q.boundary = p.interval_boundary();
  q.glb = p.glb();
  if (q.glb && q.draco.parts > 1) {
    return absl::InvalidArgumentError("glb sends one file: draco_parts must be 0 or 1 with it");
  }
  return q;
}

v1::ExtractRequest ToProto(const ExtractQuery& q) {
  v1::ExtractRequest p;
  const IsosurfaceRequest& r = q.request;
  p.set_volume_id(q.volume_id);
  p.set_full(r.full);
  FillPartitionProto(r, &p);
  p.set_normals(r.normals);
  p.set_draco_position_bits(static_cast<uint32_t>(q.draco.position_bits));
  p.set_draco_speed(static_cast<uint32_t>(q.draco.speed));
  p.set_draco_parts(static_cast<uint32_t>(q.draco.parts));
  p.set_analyze(q.analyze);
  if (q.time) p.set_time(*q.time);
  for (double v : q.interval_isovalues) p.add_interval_isovalues(v);
  p.set_interval_boundary(q.boundary);
  p.set_glb(q.glb);
  return p;
}

v1::PrepareRequest PrepareRequestOf(const std::string& volume_id, const IsosurfaceRequest& request) {
  v1::PrepareRequest p;
  p.set_volume_id(volume_id);
  FillPartitionProto(request, &p);
  return p;
}

absl::StatusOr<IsosurfaceRequest> FromProto(const v1::PrepareRequest& p) {
  IsosurfaceRequest r;
  r.isovalue = p.has_band() ? p.band().lo() : p.isovalue();
  ARISO_RETURN_IF_ERROR(FillPartitionRequest(p.has_band(), p.band(), p.has_roi(), p.roi(), p.max_box(), p.ratio(),
                                             p.min_component(), p.move_rule(), p.max_error(), &r));
  return r;
}

}  // namespace ariso
