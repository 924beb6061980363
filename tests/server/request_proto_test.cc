// The ExtractRequest <-> ExtractQuery conversion (request_proto.h) that the
// server and ariso-client share: every request field, set by reflection so
// that a new field is covered without touching this test, survives
// request -> query -> request. A field either direction forgets fails here.
#include "request_proto.h"

#include <string>

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include "fill_every.h"

namespace ariso {
namespace {

TEST(RequestProto, EveryRequestFieldSurvivesTheQueryRoundTrip) {
  v1::ExtractRequest request;
  int k = 0;
  testing::FillEvery(&request, k);
  request.set_draco_speed(7);  // within 0..10, which FromProto checks
  request.set_draco_parts(1);  // within 0..16, and one with glb
  request.clear_progress();    // the call's own option, not the query's
  const absl::StatusOr<ExtractQuery> query = FromProto(request);
  ASSERT_TRUE(query.ok()) << query.status();
  google::protobuf::util::MessageDifferencer differ;
  std::string differences;
  differ.ReportDifferencesToString(&differences);
  EXPECT_TRUE(differ.Compare(request, ToProto(*query))) << differences;
}

TEST(RequestProto, UnsetFieldsTakeTheDocumentedDefaults) {
  v1::ExtractRequest request;
  request.set_volume_id("head");
  const absl::StatusOr<ExtractQuery> q = FromProto(request);
  ASSERT_TRUE(q.ok()) << q.status();
  EXPECT_EQ(q->request.max_box, 8);
  EXPECT_EQ(q->request.ratio, 4);
  EXPECT_EQ(q->draco.position_bits, 14);
  EXPECT_EQ(q->draco.speed, 8);
  EXPECT_FALSE(q->request.band.has_value());
  EXPECT_FALSE(q->time.has_value());
}

TEST(RequestProto, OutOfRangeValuesAreRefused) {
  for (const auto& [name, change] : std::initializer_list<std::pair<const char*, void (*)(v1::ExtractRequest&)>>{
           {"max_box", [](v1::ExtractRequest& r) { r.set_max_box(4096); }},
           {"ratio", [](v1::ExtractRequest& r) { r.set_ratio((1u << 20) + 1); }},
           {"min_component", [](v1::ExtractRequest& r) { r.set_min_component((uint64_t{1} << 40) + 1); }},
           {"draco_position_bits", [](v1::ExtractRequest& r) { r.set_draco_position_bits(31); }},
           {"draco_speed", [](v1::ExtractRequest& r) { r.set_draco_speed(11); }},
           {"draco_parts", [](v1::ExtractRequest& r) { r.set_draco_parts(17); }},
           {"move_rule", [](v1::ExtractRequest& r) { r.set_move_rule(static_cast<v1::MoveRule>(77)); }},
           {"roi", [](v1::ExtractRequest& r) { r.mutable_roi()->add_lo(1); }},
       }) {
    v1::ExtractRequest r;
    change(r);
    const absl::StatusOr<ExtractQuery> q = FromProto(r);
    EXPECT_EQ(q.status().code(), absl::StatusCode::kInvalidArgument) << name;
  }
}

}  // namespace
}  // namespace ariso
