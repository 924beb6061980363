// The band's edge index (element_edges.h) on random fields: it holds exactly
// the active elements and cuttable edges, numbered by key, and extracting
// through it gives, at every isovalue of the band, the mesh that an index
// of that isovalue alone gives.
#include "ariso/extract/element_edges.h"

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/extract/adaptive.h"
#include "dimension_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::ForEachSeed;
using testing::RandomField;
using testing::Trials;

template <class T>
class ElementEdgesTest : public ::testing::Test {};
TYPED_TEST_SUITE(ElementEdgesTest, testing::Dimensions);

// A random field's band, cleanup and partition.
template <int D>
struct BandTrial {
  explicit BandTrial(uint64_t seed) : rng(seed), g(RandomField<D>(rng, 4, D == 3 ? 14 : 7, 0.2)) {
    const double a = std::uniform_real_distribution<double>(-0.3, 0.3)(rng);
    const double w = std::uniform_real_distribution<double>(0, 0.4)(rng);
    band = {a, a + w};
    StageSeconds seconds;
    flags = *PrepareBand(g, band, rng() % 2 == 0 ? 0 : 3, &seconds);
    partition = *PreparePartition(g, flags, {.max_box = rng() % 2 == 0 ? 4 : 8}, &seconds);
  }
  std::mt19937_64 rng;
  Grid<D> g;
  Band band;
  BandFlags<D> flags;
  AdaptiveMesh<D> partition;
};

double Labelled(double v) { return std::isnan(v) ? -std::numeric_limits<double>::infinity() : v; }

// The pipeline's index, and indexes sorted in slabs of 1 and 7 slots (many
// slabs on these small grids, where the default sorts every slot at once).
TYPED_TEST(ElementEdgesTest, HoldsTheActiveElementsAndCuttableEdgesNumberedByKey) {
  constexpr int D = TypeParam::kDim;
  constexpr int kEdges = kCubeEdges<D>;
  ForEachSeed(7100, Trials(D == 3 ? 300 : 60), [](uint64_t seed) {
    SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed);
    const BandTrial<D> t(seed);
    const Elements<D>& elements = t.partition.mesh.elements;
    const auto value = [&](int64_t i) { return Labelled(t.flags.overlay.Value(t.g, i)); };
    // Some isovalue of the band gives values in [lo, hi] two labels.
    const auto cut = [&](double lo, double hi) { return lo < hi && lo <= t.band.hi && hi > t.band.lo; };
    std::vector<uint32_t> active;
    for (size_t k = 0; k < elements.corners.size(); ++k) {
      double lo = INFINITY, hi = -INFINITY;
      for (const int64_t c : elements.corners[k]) lo = std::min(lo, value(c)), hi = std::max(hi, value(c));
      if (cut(lo, hi)) active.push_back(static_cast<uint32_t>(k));
    }
    const auto check = [&](const ElementEdges<D>& index) {
      EXPECT_EQ(index.band, t.band);
      ASSERT_EQ(index.active, active);
      ASSERT_EQ(index.cuttable.size(), active.size());
      ASSERT_EQ(index.first.size(), active.size());
      // Every cuttable edge has the number of its key's rank; the others
      // none; and its slot is where its key first appears.
      std::map<std::pair<int64_t, int64_t>, std::pair<std::set<uint32_t>, uint32_t>> of_key;
      size_t cuttable = 0;
      for (size_t k = 0; k < active.size(); ++k) {
        for (int j = 0; j < kEdges; ++j) {
          const CubeEdge& edge = CubeEdges<D>()[static_cast<size_t>(j)];
          const int64_t a = elements.corners[active[k]][edge.lo], b = elements.corners[active[k]][edge.hi];
          const bool expected = a != b && cut(std::min(value(a), value(b)), std::max(value(a), value(b)));
          ASSERT_EQ((index.cuttable[k] >> j & 1) != 0, expected) << "element " << active[k] << ", cube edge " << j;
          if (expected) {
            auto [it, fresh] = of_key.try_emplace({std::min(a, b), std::max(a, b)});
            it->second.first.insert(index.Number(k, j));
            if (fresh) it->second.second = static_cast<uint32_t>(k * kEdges + static_cast<size_t>(j));
            ++cuttable;
          }
        }
      }
      EXPECT_EQ(index.numbers.size(), cuttable);
      ASSERT_EQ(index.edges(), of_key.size());
      uint32_t rank = 0;
      for (const auto& [key, numbers_and_slot] : of_key) {
        EXPECT_EQ(numbers_and_slot.first, std::set<uint32_t>{rank});  // one number per key, in key order
        EXPECT_EQ(index.slots[rank], numbers_and_slot.second);
        ++rank;
      }
    };
    check(t.partition.edges);
    for (const size_t slab : {size_t{1}, size_t{7}}) {
      SCOPED_TRACE(::testing::Message() << "slabs of " << slab << " slots");
      check(*IndexElementEdges(t.g, t.flags.overlay, elements, t.band, nullptr, slab));
    }
  });
}

TYPED_TEST(ElementEdgesTest, ABandsIndexExtractsWhatEachIsovaluesOwnIndexDoes) {
  constexpr int D = TypeParam::kDim;
  ForEachSeed(7500, Trials(D == 3 ? 300 : 60), [](uint64_t seed) {
    SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed);
    BandTrial<D> t(seed);
    const Elements<D>& elements = t.partition.mesh.elements;
    // The band's ends, sample values inside it (where a label changes) and
    // random points.
    std::vector<double> isovalues = {t.band.lo, t.band.hi};
    for (int64_t i = 0; i < t.g.num_vertices(); i += 7) {
      const double v = t.flags.overlay.Value(t.g, i);
      if (t.band.Contains(v)) isovalues.push_back(v);
    }
    for (int k = 0; k < 4; ++k) {
      isovalues.push_back(std::uniform_real_distribution<double>(t.band.lo, t.band.hi)(t.rng));
    }
    for (const double iso : isovalues) {
      SCOPED_TRACE(::testing::Message() << "isovalue " << iso);
      const auto own = IndexElementEdges(t.g, t.flags.overlay, elements, Band::Of(iso));
      ASSERT_OK(own);
      EXPECT_LE(own->edges(), t.partition.edges.edges());
      for (const bool normals : {false, true}) {
        const auto a = ExtractElements(t.g, t.flags.overlay, elements, t.partition.edges, iso, {.normals = normals});
        const auto b = ExtractElements(t.g, t.flags.overlay, elements, *own, iso, {.normals = normals});
        ASSERT_OK(a);
        ASSERT_OK(b);
        EXPECT_EQ(a->simplices, b->simplices);
        EXPECT_EQ(a->positions, b->positions);
        EXPECT_EQ(a->normals, b->normals);
      }
    }
  });
}

TEST(ElementEdges, RefusesAnIsovalueOutsideItsBandAndAnotherPartitionsIndex) {
  BandTrial<3> t(7900);
  const Elements<3>& elements = t.partition.mesh.elements;
  const auto outside = ExtractElements(t.g, t.flags.overlay, elements, t.partition.edges, t.band.hi + 1);
  EXPECT_EQ(outside.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(outside.status().message().find("outside the band"), std::string::npos) << outside.status();
  ElementEdges<3> other = t.partition.edges;
  other.first.pop_back();
  EXPECT_EQ(ExtractElements(t.g, t.flags.overlay, elements, other, t.band.lo).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(IndexElementEdges(t.g, t.flags.overlay, elements, {1, 0}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace ariso
