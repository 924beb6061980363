// The regression cases of ../shared/cases/ named in docs/design.md.
#include <variant>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/adaptive/band_flags.h"
#include "ariso/adaptive/conform.h"
#include "ariso/analysis/mesh_check.h"
#include "ariso/extract/extract_elements.h"
#include "ariso/extract/isosurface.h"
#include "ariso/volumes/volume_io.h"
#include "partition_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::Covers;
using testing::ExpectCrackFree;
using testing::FullTopology;
using testing::WithUnitCubes;

TEST(Regression, TopologyCase1KeepsFullResolutionTopology) {
  // docs/design.md §2.3.1: the literal paper §5 gives Euler -25 for the big
  // component here instead of -23.
  auto volume = ReadVolume(testing::SharedDir() + "/cases/topology-case-1.nrrd");
  ASSERT_OK(volume);
  const Grid<3>& g = std::get<Grid<3>>(*volume);
  const double iso = -0.181;
  const Partition<3> p = WithUnitCubes<3>(
      g.dims, {Box<3>{{10, 6, 8}, {11, 8, 10}}, Box<3>{{11, 6, 8}, {12, 8, 10}}, Box<3>{{10, 6, 10}, {11, 8, 11}},
               Box<3>{{10, 6, 11}, {11, 8, 12}}, Box<3>{{11, 6, 10}, {12, 8, 11}}, Box<3>{{11, 6, 11}, {12, 8, 12}},
               Box<3>{{12, 6, 8}, {14, 8, 10}}, Box<3>{{12, 6, 10}, {14, 8, 12}}});
  ASSERT_TRUE(Covers(p));
  const BandFlags<3> flags = *ComputeBandFlags(g, Band::Of(iso), 0, {});
  auto conformed = Conform(g, p, flags);
  ASSERT_OK(conformed);
  EXPECT_GT(conformed->refinements, 0);  // the fix had to act
  auto mesh =
      ExtractElements(g, {}, conformed->elements, *IndexElementEdges(g, {}, conformed->elements, Band::Of(iso)), iso);
  ASSERT_OK(mesh);
  const MeshTopology a = AnalyzeMesh(*mesh), f = FullTopology(g, iso);
  ExpectCrackFree(a);
  EXPECT_EQ(f.euler_per_component[0], -23);
  EXPECT_EQ(a.components, f.components);
  EXPECT_EQ(SortedEuler(a), SortedEuler(f));
  // And the partition ariso builds itself.
  auto own = ExtractIsosurface(g, {.isovalue = iso});
  ASSERT_OK(own);
  EXPECT_EQ(SortedEuler(AnalyzeMesh(own->mesh)), SortedEuler(f));
}

}  // namespace
}  // namespace ariso
