#include "ariso/base/json.h"

#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace ariso {
namespace {

TEST(Json, NestsObjectsAndArraysWithSeparators) {
  JsonWriter j;
  j.BeginObject();
  j.Member("a", 1);
  j.ArrayMember("b", std::vector<int64_t>{2, 3});
  j.Key("c");
  j.BeginObject();
  j.Member("d", true);
  j.Member("e", "x");
  j.EndObject();
  j.Member("f", 0.5);
  j.EndObject();
  EXPECT_EQ(j.str(), R"({"a": 1, "b": [2, 3], "c": {"d": true, "e": "x"}, "f": 0.5})");
}

TEST(Json, EscapesStringsAndWritesNonFiniteAsNull) {
  JsonWriter j;
  j.BeginArray();
  j.String("q\"b\\n\n\x01");
  j.Double(std::numeric_limits<double>::quiet_NaN());
  j.Double(-std::numeric_limits<double>::infinity());
  j.Double(1e300);
  j.EndArray();
  EXPECT_EQ(j.str(), R"(["q\"b\\n\n\u0001", null, null, 1e+300])");
}

}  // namespace
}  // namespace ariso
