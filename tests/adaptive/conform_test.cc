// Conform's rounds (conform.h) against a computation from scratch. The rounds
// keep split axes and moves between refinements and compute again only what
// a halving can change; so the elements they end with must be exactly those
// that splitting and contracting their final balanced partition from scratch
// gives (preprocess_split.h, then contract.h with every box corner free to
// hang), on many random fields, 3D and 4D, with and without bands and
// cleanup, for each move rule. Every trial has its own seed, printed on
// failure; ARISO_ADAPTIVE_SEED replays one, ARISO_ADAPTIVE_TRIALS changes
// the count.
#include "ariso/adaptive/conform.h"

#include <algorithm>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/adaptive/balance.h"
#include "ariso/adaptive/contract.h"
#include "ariso/adaptive/partition.h"
#include "ariso/adaptive/preprocess_split.h"
#include "dimension_test_util.h"
#include "partition_test_util.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::Covers;
using testing::ForEachSeed;
using testing::RandomField;
using testing::Trials;

template <class T>
class ConformProperty : public ::testing::Test {};
TYPED_TEST_SUITE(ConformProperty, testing::Dimensions);

// Adds to `refined` when the trial took a local round (after a refinement,
// around the boxes it changed).
template <int D>
void CheckRoundsAgainstScratch(uint64_t seed, int& refined) {
  std::mt19937_64 rng(seed);
  // Noisy, so that moves change signs and rounds refine.
  const int64_t max_size = D == 3 ? 40 : 13;
  const Grid<D> g = RandomField<D>(rng, 4, max_size, std::uniform_real_distribution<double>(0.02, 0.25)(rng));
  const double iso = std::uniform_real_distribution<double>(-0.3, 0.3)(rng);
  const bool banded = rng() % 2 == 0;
  const Band band = banded ? Band{iso - std::uniform_real_distribution<double>(0, 0.3)(rng),
                                  iso + std::uniform_real_distribution<double>(0, 0.3)(rng)}
                           : Band::Of(iso);
  const int64_t cleanup = banded && rng() % 2 == 0 ? 8 : 0;
  const int max_box = 2 << (rng() % 4);
  const int ratio = 1 << (rng() % 4);
  const MoveRule rule =
      std::array{MoveRule::kChecked, MoveRule::kChecked, MoveRule::kStrict, MoveRule::kPaper}[rng() % 4];
  const double max_error = rng() % 4 == 0 ? 0.8 : 0;
  SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << D << "D, band " << band.lo
                                    << ":" << band.hi << ", cleanup " << cleanup << ", max box " << max_box
                                    << ", ratio " << ratio << ", rule " << static_cast<int>(rule) << ", max error "
                                    << max_error << ")");
  const auto flags = ComputeBandFlags(g, band, cleanup, {});
  ASSERT_OK(flags);
  const auto partition = ComputePartition(g, *flags, {.max_box = max_box, .ratio = ratio, .max_error = max_error});
  ASSERT_OK(partition);
  Partition<D> balanced;
  const auto conformed = Conform(g, *partition, *flags, rule, max_error, nullptr, {}, &balanced);
  ASSERT_OK(conformed);
  refined +=
      std::any_of(conformed->rounds.begin(), conformed->rounds.end(), [](const ConformRound& r) { return !r.full; });

  ASSERT_TRUE(Covers(balanced));
  const auto rebalanced = Balance(balanced);
  ASSERT_OK(rebalanced);
  EXPECT_EQ(rebalanced->boxes.size(), balanced.boxes.size()) << "the final partition is not balanced";
  const SplitPartition<D> split = PreprocessSplit(balanced);
  const auto scratch = ContractHangingVertices(split.pieces);
  ASSERT_OK(scratch);
  EXPECT_EQ(conformed->pieces, static_cast<int64_t>(split.pieces.boxes.size()));
  EXPECT_EQ(conformed->hanging_moved, static_cast<int64_t>(scratch->moves.size()));
  std::vector<ElementCorners<D>> kept;
  for (const ElementCorners<D>& e : scratch->elements.corners) {
    bool all_above = true, all_below = true;
    for (int64_t v : e) {
      all_above &= flags->labels_hi().AtVertex(v);
      all_below &= !flags->lo.AtVertex(v);
    }
    if (!all_above && !all_below) kept.push_back(e);
  }
  ASSERT_EQ(conformed->elements.corners.size(), kept.size());
  for (size_t k = 0; k < kept.size(); ++k) {
    ASSERT_EQ(conformed->elements.corners[k], kept[k]) << "element " << k;
  }
}

TYPED_TEST(ConformProperty, RoundsEndWithWhatSplittingAndContractingFromScratchGives) {
  constexpr int D = TypeParam::kDim;
  const int trials = Trials(D == 3 ? 400 : 400);
  int refined = 0;
  ForEachSeed(D == 3 ? 7000000 : 7100000, trials, [&](uint64_t seed) { CheckRoundsAgainstScratch<D>(seed, refined); });
  // The rounds after a refinement are what this checks: enough trials take them.
  if (std::getenv("ARISO_ADAPTIVE_SEED") == nullptr) {
    EXPECT_GT(refined, trials / 20);
  }
}

}  // namespace
}  // namespace ariso
