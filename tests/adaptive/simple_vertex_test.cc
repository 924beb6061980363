// Simple vertices (simple_vertex.h) against their definition on many random
// fields, 3D and 4D: flipping a vertex the test calls simple leaves the
// full-resolution isosurface (extract_full.h) with the same components and
// Euler characteristics (analysis/mesh_check.h); some flips it refuses do
// change them, so the test is not vacuous; the memo answers as the test
// itself does.
#include "ariso/adaptive/simple_vertex.h"

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/analysis/mesh_check.h"
#include "ariso/base/sign_labels.h"
#include "ariso/extract/extract_full.h"
#include "dimension_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::RandomField;

template <class T>
class SimpleVertex : public ::testing::Test {};
TYPED_TEST_SUITE(SimpleVertex, testing::Dimensions);

// Components and the multiset of their Euler characteristics.
template <int D>
std::pair<int64_t, std::vector<int64_t>> Topology(const Grid<D>& g, double iso) {
  const auto labels = ComputeSignLabels(g, iso);
  EXPECT_TRUE(labels.ok());
  const auto mesh = ExtractFull(g, *labels, iso);
  EXPECT_TRUE(mesh.ok());
  const MeshTopology t = AnalyzeMesh(*mesh);
  std::vector<int64_t> euler = t.euler_per_component;
  std::sort(euler.begin(), euler.end());
  return {t.components, euler};
}

TYPED_TEST(SimpleVertex, FlippingASimpleVertexKeepsTheFullResolutionTopology) {
  constexpr int D = TypeParam::kDim;
  std::mt19937_64 rng(D == 3 ? 5100 : 5200);
  int simple = 0, refused = 0, refused_changing = 0;
  SimpleVertexTest<D> memo;
  for (int trial = 0; trial < (D == 3 ? 60 : 25); ++trial) {
    const Grid<D> g = RandomField<D>(rng, 4, D == 3 ? 10 : 6, 0.3);
    const double iso = std::uniform_real_distribution<double>(-0.2, 0.2)(rng);
    const auto before = Topology(g, iso);
    const auto& samples = std::get<std::vector<float>>(g.samples);
    for (int k = 0; k < 12; ++k) {
      const int64_t v = static_cast<int64_t>(rng() % static_cast<uint64_t>(g.num_vertices()));
      const auto plus = [&](int64_t i) { return samples[static_cast<size_t>(i)] > iso; };
      const bool is_simple = IsSimpleVertex<D>(g.dims, v, plus);
      EXPECT_EQ(memo(g.dims, v, plus), is_simple) << "trial " << trial << " vertex " << v;
      std::vector<float> flipped = samples;
      flipped[static_cast<size_t>(v)] = static_cast<float>(plus(v) ? iso - 1 : iso + 1);
      const auto after = Topology(*MakeGrid<D>(g.dims, std::move(flipped)), iso);
      if (is_simple) {
        ++simple;
        EXPECT_EQ(after, before) << "trial " << trial << " vertex " << v
                                 << ": simple, but the flip changed the topology";
      } else {
        ++refused;
        refused_changing += after != before;
      }
    }
  }
  EXPECT_GT(simple, 20);
  EXPECT_GT(refused_changing, 0) << refused << " refused flips, none changed the topology";
}

}  // namespace
}  // namespace ariso
