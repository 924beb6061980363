// The move check (move_check.h) decides each element by the faces on its
// corners, so its verdict must not depend on where the elements sit in
// their array: on many random noisy 3D fields, with and without a band, the
// elements the paper's rule makes (every move allowed, so that some of them
// fail) are checked, then checked again shuffled, with their ids shuffled
// alongside; the failing elements are the same. (In 4D the paper's rule
// made no failing element on 100 random fields nor on 100 noisy 4D
// spheres, so the test would compare empty sets; 4D runs the same
// template code.) Every trial has its own seed, printed on failure;
// ARISO_ADAPTIVE_SEED replays one, ARISO_ADAPTIVE_TRIALS changes the count.
#include "ariso/adaptive/move_check.h"

#include <algorithm>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "adaptive_test_util.h"
#include "ariso/adaptive/band_flags.h"
#include "ariso/adaptive/conform.h"
#include "ariso/adaptive/partition.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::ForEachSeed;
using testing::RandomField;
using testing::Trials;

// Adds to `failing` the elements that fail in the trial.
template <int D>
void CheckShuffledAlike(uint64_t seed, int64_t& failing) {
  std::mt19937_64 rng(seed);
  const Grid<D> g = RandomField<D>(rng, 4, 32, std::uniform_real_distribution<double>(0.05, 0.3)(rng));
  const double iso = std::uniform_real_distribution<double>(-0.3, 0.3)(rng);
  const Band band = rng() % 2 == 0 ? Band{iso - std::uniform_real_distribution<double>(0, 0.3)(rng),
                                          iso + std::uniform_real_distribution<double>(0, 0.3)(rng)}
                                   : Band::Of(iso);
  SCOPED_TRACE(::testing::Message() << "replay with ARISO_ADAPTIVE_SEED=" << seed << " (" << D << "D, band " << band.lo
                                    << ":" << band.hi << ")");
  const auto flags = ComputeBandFlags(g, band, 0, {});
  ASSERT_OK(flags);
  const auto partition = ComputePartition(g, *flags, {.max_box = 8, .ratio = 1 << (rng() % 4)});
  ASSERT_OK(partition);
  const auto conformed = Conform(g, *partition, *flags, MoveRule::kPaper, 0, nullptr, {});
  ASSERT_OK(conformed);
  const Elements<D>& elements = conformed->elements;
  const size_t n = elements.corners.size();
  std::vector<int32_t> all(n);
  std::iota(all.begin(), all.end(), 0);
  std::vector<int64_t> ids(n);
  std::iota(ids.begin(), ids.end(), int64_t{0});
  const auto before = FailingElements(g, flags->overlay, band, elements, all, ids);
  ASSERT_OK(before);
  failing += static_cast<int64_t>(before->size());

  // Element k goes to place[k], keeping its id.
  std::vector<int32_t> place(n);
  std::iota(place.begin(), place.end(), 0);
  std::shuffle(place.begin(), place.end(), rng);
  Elements<D> shuffled;
  shuffled.dims = elements.dims;
  shuffled.corners.resize(n);
  std::vector<int64_t> shuffled_ids(n);
  for (size_t k = 0; k < n; ++k) {
    shuffled.corners[static_cast<size_t>(place[k])] = elements.corners[k];
    shuffled_ids[static_cast<size_t>(place[k])] = ids[k];
  }
  const auto after = FailingElements(g, flags->overlay, band, shuffled, all, shuffled_ids);
  ASSERT_OK(after);
  std::vector<int32_t> back;
  for (int32_t k : *after) back.push_back(static_cast<int32_t>(shuffled_ids[static_cast<size_t>(k)]));
  std::sort(back.begin(), back.end());
  EXPECT_EQ(back, *before);
}

TEST(MoveCheck, FailsTheSameElementsInAnyOrder) {
  int64_t failing = 0;
  ForEachSeed(9100000, Trials(400), [&](uint64_t seed) { CheckShuffledAlike<3>(seed, failing); });
  // Not vacuous: the paper's rule makes elements that fail (21 in the 400
  // trials of the default seeds).
  EXPECT_GT(failing, 0);
}

}  // namespace
}  // namespace ariso
