// The Extract header <-> stats conversion (header_proto.h) that the server
// and ariso-client share: every header field, set by reflection so that a
// new field is covered without touching this test, survives header ->
// stats -> header. A field either direction forgets fails here.
#include "header_proto.h"

#include <string>

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include "fill_every.h"

namespace ariso {
namespace {

TEST(HeaderProto, EveryHeaderFieldSurvivesTheStatsRoundTrip) {
  v1::ExtractHeader header;
  int k = 0;
  testing::FillEvery(&header, k);
  // Set by the service from the bytes it sends, not stats (header_proto.h);
  // the Draco report is read from Draco headers.
  header.clear_bounds_min();
  header.clear_bounds_max();
  header.clear_part_bytes();
  header.set_encoding(v1::MESH_ENCODING_DRACO);
  // Stages are typed in the stats: the names they have (below: unknown ones).
  for (int i = 0; i < header.seconds_size(); ++i) {
    header.mutable_seconds(i)->set_stage(std::string(kStageNames[static_cast<size_t>(i) % kStageNames.size()]));
  }
  v1::ExtractHeader back;
  ToProto(FromProto(header), &back);
  back.set_encoding(header.encoding());
  google::protobuf::util::MessageDifferencer differ;
  std::string differences;
  differ.ReportDifferencesToString(&differences);
  EXPECT_TRUE(differ.Compare(header, back)) << differences;
}

TEST(HeaderProto, StagesKeepTheirOrderAndUnknownOnesAreLeftOut) {
  v1::ExtractHeader header;
  for (const char* name : {"partition", "queue-of-a-newer-server", "flags", "total"}) {
    v1::StageTime* t = header.add_seconds();
    t->set_stage(name);
    t->set_seconds(static_cast<double>(header.seconds_size()));
  }
  const ExtractStats s = FromProto(header);
  EXPECT_EQ(s.seconds, (StageSeconds{{Stage::kPartition, 1}, {Stage::kFlags, 3}, {Stage::kTotal, 4}}));
  for (size_t k = 0; k < kStageNames.size(); ++k) EXPECT_EQ(StageOf(kStageNames[k]), static_cast<Stage>(k));
}

TEST(HeaderProto, TopologyDimensionAndDracoFollowTheEncoding) {
  v1::ExtractHeader header;
  header.set_draco_separated_points(3);
  header.set_encoding(v1::MESH_ENCODING_ARISO_TET);
  ExtractStats s = FromProto(header);
  EXPECT_EQ(s.topology_dimension, 4);
  EXPECT_FALSE(s.draco.has_value());
  header.set_encoding(v1::MESH_ENCODING_DRACO);
  s = FromProto(header);
  EXPECT_EQ(s.topology_dimension, 3);
  ASSERT_TRUE(s.draco.has_value());
  EXPECT_EQ(s.draco->separated, 3);
}

}  // namespace
}  // namespace ariso
