// The Extract header <-> stats conversion (header_proto.h) that the server
// and ariso-client share: every header field, set by reflection so that a
// new field is covered without touching this test, survives header ->
// stats -> header. A field either direction forgets fails here.
#include "header_proto.h"

#include <string>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"

namespace ariso {
namespace {

using google::protobuf::FieldDescriptor;
using google::protobuf::Message;

// Sets every field of `m`, recursively, to a value other than its default:
// numbers from the counter k, strings "s<k>", bools true, enums their last
// value; repeated fields get one element.
void FillEvery(Message* m, int& k) {
  const google::protobuf::Descriptor* d = m->GetDescriptor();
  const google::protobuf::Reflection* r = m->GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    const bool rep = f->is_repeated();
    ++k;
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_INT32: rep ? r->AddInt32(m, f, k) : r->SetInt32(m, f, k); break;
      case FieldDescriptor::CPPTYPE_INT64: rep ? r->AddInt64(m, f, k) : r->SetInt64(m, f, k); break;
      case FieldDescriptor::CPPTYPE_UINT32: rep ? r->AddUInt32(m, f, k) : r->SetUInt32(m, f, k); break;
      case FieldDescriptor::CPPTYPE_UINT64: rep ? r->AddUInt64(m, f, k) : r->SetUInt64(m, f, k); break;
      case FieldDescriptor::CPPTYPE_DOUBLE: rep ? r->AddDouble(m, f, k + 0.5) : r->SetDouble(m, f, k + 0.5); break;
      case FieldDescriptor::CPPTYPE_FLOAT: rep ? r->AddFloat(m, f, static_cast<float>(k) + 0.5f) : r->SetFloat(m, f, static_cast<float>(k) + 0.5f); break;
      case FieldDescriptor::CPPTYPE_BOOL: rep ? r->AddBool(m, f, true) : r->SetBool(m, f, true); break;
      case FieldDescriptor::CPPTYPE_STRING: {
        const std::string s = absl::StrCat("s", k);
        rep ? r->AddString(m, f, s) : r->SetString(m, f, s);
        break;
      }
      case FieldDescriptor::CPPTYPE_ENUM: {
        const auto* last = f->enum_type()->value(f->enum_type()->value_count() - 1);
        rep ? r->AddEnum(m, f, last) : r->SetEnum(m, f, last);
        break;
      }
      case FieldDescriptor::CPPTYPE_MESSAGE: FillEvery(rep ? r->AddMessage(m, f) : r->MutableMessage(m, f), k); break;
    }
  }
}

TEST(HeaderProto, EveryHeaderFieldSurvivesTheStatsRoundTrip) {
  v1::ExtractHeader header;
  int k = 0;
  FillEvery(&header, k);
  // Set by the service from the bytes it sends, not stats (header_proto.h);
  // the Draco report is read from Draco headers.
  header.clear_bounds_min();
  header.clear_bounds_max();
  header.set_encoding(v1::MESH_ENCODING_DRACO);
  v1::ExtractHeader back;
  ToProto(FromProto(header), &back);
  back.set_encoding(header.encoding());
  google::protobuf::util::MessageDifferencer differ;
  std::string differences;
  differ.ReportDifferencesToString(&differences);
  EXPECT_TRUE(differ.Compare(header, back)) << differences;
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
