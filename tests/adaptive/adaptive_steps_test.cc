// Each adaptive step on hand-made inputs (DESIGN.md §2.1-2.5), and the
// regression case of DESIGN.md §2.3.1.
#include <algorithm>
#include <map>
#include <random>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "adaptive_test_util.h"
#include "partition_test_util.h"
#include "ariso/extract/adaptive.h"
#include "ariso/adaptive/balance.h"
#include "ariso/base/box_index.h"
#include "ariso/adaptive/cleanup.h"
#include "ariso/adaptive/contract.h"
#include "ariso/adaptive/monotonicity.h"
#include "ariso/adaptive/preprocess_split.h"
#include "ariso/base/synthetic.h"
#include "ariso/base/vertex_set.h"
#include "test_util.h"

namespace ariso {
namespace {

using testing::Covers;
using testing::ExpectCrackFree;
using testing::FullTopology;
using testing::PartialOverlaps;
using testing::RandomField;
using testing::UnbalancedEdges;
using testing::WithUnitCubes;

TEST(Balance, SplitsThePartialOverlapOfDesign) {
  // A = [0,2]x[0,4]x[0,1] and B = [2,4]x[0,1]x[0,4] touch in [0,1]x[0,1] at x = 2:
  // a face of neither.
  const Box<3> a{{0, 0, 0}, {2, 4, 1}}, b{{2, 0, 0}, {4, 1, 4}};
  const Partition<3> p = WithUnitCubes<3>({5, 5, 5}, {a, b});
  ASSERT_EQ(PartialOverlaps(p), 1);
  auto balanced = Balance(p);
  ASSERT_OK(balanced);
  EXPECT_TRUE(Covers(*balanced));
  EXPECT_EQ(PartialOverlaps(*balanced), 0);
  EXPECT_EQ(UnbalancedEdges(*balanced), 0);
}

TEST(Balance, MakesEdgesTwoToOne) {
  // An 8-cube beside unit cubes: its edges hold unit edges, 8:1.
  const Partition<3> p = WithUnitCubes<3>({10, 9, 9}, {Box<3>{{0, 0, 0}, {8, 8, 8}}});
  ASSERT_GT(UnbalancedEdges(p), 0);
  auto balanced = Balance(p);
  ASSERT_OK(balanced);
  EXPECT_TRUE(Covers(*balanced));
  EXPECT_EQ(UnbalancedEdges(*balanced), 0);
  EXPECT_EQ(PartialOverlaps(*balanced), 0);
  // Only the edges on the x = 8 face hold unit edges: the box is cut along
  // y and z to 2, and keeps its full length along x (its x-edges contain no
  // other box's edge).
  for (const auto& b : balanced->boxes) {
    if (b.lo[0] == 0) {
      EXPECT_EQ(b.size(0), 8);
      EXPECT_EQ(b.size(1), 2);
      EXPECT_EQ(b.size(2), 2);
    }
  }
}

TEST(Balance, RandomPartitionsEndBalanced) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 60; ++trial) {
    const Grid<3> g = RandomField<3>(rng, 5, 20, 0.2);
    const BandFlags<3> flags = ComputeBandFlags(g, Band::Of(0.0), 0, {});
    auto p = ComputePartition(g, flags, {.max_box = trial % 2 ? 8 : 4, .ratio = trial % 3 ? 4 : 2});
    ASSERT_OK(p);
    ASSERT_TRUE(Covers(*p));
    auto balanced = Balance(*p);
    ASSERT_OK(balanced);
    EXPECT_TRUE(Covers(*balanced));
    EXPECT_EQ(PartialOverlaps(*balanced), 0) << "trial " << trial;
    EXPECT_EQ(UnbalancedEdges(*balanced), 0) << "trial " << trial;
  }
}

// The sparse index (one owner per 8^D block where one box owns it) against
// a plain array of owners, through random boxes assigned over each other
// (blocks go dense and back to one owner), with Neighbours against a scan.
template <int D>
void ExpectIndexAgreesWithAnArray(uint64_t seed, int trials, int64_t max_size) {
  std::mt19937_64 rng(seed);
  for (int trial = 0; trial < trials; ++trial) {
    std::array<int64_t, D> dims{};
    for (auto& d : dims) d = std::uniform_int_distribution<int64_t>(2, max_size)(rng);
    BoxIndex<D> index(dims);
    std::map<Coord<D>, int32_t> owner;  // unset: -1
    std::vector<Box<D>> boxes;
    for (int k = 0; k < 30; ++k) {
      Box<D> b;
      for (int a = 0; a < D; ++a) {
        const auto cubes = static_cast<int32_t>(dims[a] - 1);
        b.lo[a] = std::uniform_int_distribution<int32_t>(0, cubes - 1)(rng);
        // Small boxes, and now and then one covering whole blocks.
        const int32_t side = k % 5 == 0 ? 16 : std::uniform_int_distribution<int32_t>(1, 5)(rng);
        b.hi[a] = std::min(cubes, b.lo[a] + side);
      }
      const auto id = static_cast<int32_t>(boxes.size());
      boxes.push_back(b);
      index.Assign(b, id);
      Coord<D> c = b.lo;
      while (true) {
        owner[c] = id;
        int a = 0;
        while (a < D && c[a] + 1 == b.hi[a]) {
          c[a] = b.lo[a];
          ++a;
        }
        if (a == D) break;
        ++c[a];
      }
    }
    const auto expected = [&](const Coord<D>& c) {
      const auto it = owner.find(c);
      return it == owner.end() ? -1 : it->second;
    };
    // Every cube, and one step outside the grid.
    Coord<D> c{};
    for (int a = 0; a < D; ++a) c[a] = -1;
    while (true) {
      bool inside = true;
      for (int a = 0; a < D; ++a) inside &= c[a] >= 0 && c[a] < dims[a] - 1;
      ASSERT_EQ(index.Owner(c), inside ? expected(c) : -1) << "trial " << trial;
      int a = 0;
      while (a < D && c[a] == dims[a] - 1) {
        c[a] = -1;
        ++a;
      }
      if (a == D) break;
      ++c[a];
    }
    // Neighbours of each box that still owns a cube, against the cubes
    // around it.
    std::vector<int32_t> got;
    for (size_t id = 0; id < boxes.size(); ++id) {
      const Box<D>& b = boxes[id];
      std::vector<int32_t> want;
      Coord<D> q{};
      for (int a = 0; a < D; ++a) q[a] = b.lo[a] - 1;
      while (true) {
        bool shell = false;
        for (int a = 0; a < D; ++a) shell |= q[a] < b.lo[a] || q[a] >= b.hi[a];
        const int32_t o = index.Owner(q);
        if (shell && o >= 0 && o != static_cast<int32_t>(id)) want.push_back(o);
        int a = 0;
        while (a < D && q[a] == b.hi[a]) {
          q[a] = b.lo[a] - 1;
          ++a;
        }
        if (a == D) break;
        ++q[a];
      }
      std::sort(want.begin(), want.end());
      want.erase(std::unique(want.begin(), want.end()), want.end());
      index.Neighbours(b, static_cast<int32_t>(id), got);
      ASSERT_EQ(got, want) << "trial " << trial << " box " << id;
    }
  }
}

TEST(BoxIndex, AgreesWithAnArrayOfOwners) {
  ExpectIndexAgreesWithAnArray<3>(21, 60, 40);
  ExpectIndexAgreesWithAnArray<4>(22, 20, 14);
}

// Noisy fields and larger boxes give long cascades of halvings, over many
// waves (balance.h).
TEST(Balance, NoisyPartitionsEndBalanced) {
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 60; ++trial) {
    const Grid<3> g = RandomField<3>(rng, 8, 22, 0.6);
    const BandFlags<3> flags = ComputeBandFlags(g, Band::Of(0.0), 0, {});
    auto p = ComputePartition(g, flags, {.max_box = 4 << (trial % 3), .ratio = trial % 2 ? 4 : 8});
    ASSERT_OK(p);
    auto balanced = Balance(*p);
    ASSERT_OK(balanced);
    ASSERT_TRUE(Covers(*balanced)) << "trial " << trial;
    ASSERT_EQ(PartialOverlaps(*balanced), 0) << "trial " << trial;
    ASSERT_EQ(UnbalancedEdges(*balanced), 0) << "trial " << trial;
  }
}

// Conform's rounds: halve a few boxes of a balanced set, rebalance in place
// from them; the set stays a balanced cover, and `changed` lists exactly the
// alive boxes that were not in it before.
TEST(Balance, RebalancingInPlaceAfterHalvingsEndsBalanced) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const Grid<3> g = RandomField<3>(rng, 9, 24, 0.1);
    const BandFlags<3> flags = ComputeBandFlags(g, Band::Of(0.0), 0, {});
    auto p = ComputePartition(g, flags, {.max_box = 8, .ratio = 4});
    ASSERT_OK(p);
    BoxSet<3> set(*p);
    ASSERT_TRUE(Rebalance(set).ok());
    for (int round = 0; round < 3; ++round) {
      std::vector<int32_t> before = set.AliveIds(), seeds, changed;
      std::shuffle(before.begin(), before.end(), rng);
      for (size_t k = 0; k < std::min<size_t>(4, before.size()); ++k) {
        const int32_t id = before[k];
        unsigned axes = 0;
        for (int a = 0; a < 3; ++a) axes |= (set.boxes[static_cast<size_t>(id)].size(a) > 1 ? 1u : 0u) << a;
        if (axes != 0) set.Halve(id, axes, seeds);
      }
      ASSERT_TRUE(Rebalance(set, nullptr, &seeds, &changed).ok());
      Partition<3> now;
      now.dims = p->dims;
      std::vector<int32_t> fresh;
      for (int32_t id : set.AliveIds()) {
        now.boxes.push_back(set.boxes[static_cast<size_t>(id)]);
        const bool was_alive_before_halving = std::find(before.begin(), before.end(), id) != before.end();
        if (!was_alive_before_halving) fresh.push_back(id);
      }
      EXPECT_TRUE(Covers(now)) << "trial " << trial;
      EXPECT_EQ(PartialOverlaps(now), 0) << "trial " << trial;
      EXPECT_EQ(UnbalancedEdges(now), 0) << "trial " << trial;
      std::sort(changed.begin(), changed.end());
      EXPECT_EQ(changed, fresh) << "trial " << trial;
      // The index names an alive box for every cube.
      for (const Box<3>& b : now.boxes) {
        const int32_t owner = set.index.Owner(b.lo);
        ASSERT_GE(owner, 0);
        EXPECT_TRUE(set.alive[static_cast<size_t>(owner)]);
        EXPECT_EQ(set.boxes[static_cast<size_t>(owner)].lo, b.lo);
      }
    }
  }
}

TEST(PreprocessSplit, SplitsEdgesHoldingANeighboursVertex) {
  // P = [0,2]^3 with unit cubes on its x = 2 side: their vertices sit at the
  // midpoints of P's edges along y and z, none along x.
  const Partition<3> p = WithUnitCubes<3>({4, 3, 3}, {Box<3>{{0, 0, 0}, {2, 2, 2}}});
  const SplitPartition<3> split = PreprocessSplit(p);
  int pieces_of_p = 0;
  for (size_t i = 0; i < split.pieces.boxes.size(); ++i) {
    if (split.parent[i] != 0) continue;
    ++pieces_of_p;
    const Box<3>& b = split.pieces.boxes[i];
    EXPECT_EQ(b.size(0), 2);
    EXPECT_EQ(b.size(1), 1);
    EXPECT_EQ(b.size(2), 1);
  }
  EXPECT_EQ(pieces_of_p, 4);
  // Afterwards no original vertex hangs: nothing moves.
  EXPECT_TRUE(ContractHangingVertices(split.pieces).moves.empty());
}

TEST(Contract, HangingVertexMovesToTheLowestCornerOfTheLargestFace) {
  // P = [0,2]^3 unsplit, beside four unit cubes at x in [2,3]: (2,1,1) is
  // inside P's facet x = 2, (2,1,0) (2,1,2) (2,0,1) (2,2,1) inside its edges.
  Partition<3> p;
  p.dims = {4, 3, 3};
  p.boxes = {Box<3>{{0, 0, 0}, {2, 2, 2}}};
  for (int y = 0; y < 2; ++y) {
    for (int z = 0; z < 2; ++z) p.boxes.push_back(Box<3>{{2, y, z}, {3, y + 1, z + 1}});
  }
  const Contraction<3> c = ContractHangingVertices(p);
  std::map<Coord<3>, Coord<3>> moved;
  for (const auto& m : c.moves) {
    moved[m.from] = m.to;
    EXPECT_EQ(m.host, 0);
  }
  const std::map<Coord<3>, Coord<3>> expected = {{{2, 1, 1}, {2, 0, 0}}, {{2, 1, 0}, {2, 0, 0}},
                                                 {{2, 1, 2}, {2, 0, 2}}, {{2, 0, 1}, {2, 0, 0}},
                                                 {{2, 2, 1}, {2, 2, 0}}};
  EXPECT_EQ(moved, expected);
  // The unit cube [2,3]x[1,2]x[1,2] keeps its far corners and takes the moved near ones.
  const auto& e = c.elements.corners[4];
  auto linear = [](int x, int y, int z) { return int64_t{x + 4 * (y + 3 * z)}; };
  EXPECT_EQ(e[0], linear(2, 0, 0));  // (2,1,1) moved
  EXPECT_EQ(e[1], linear(3, 1, 1));
}

TEST(ExtractElements, CollapsedElementsCarryNoSurface) {
  // One cube whose top face is contracted onto its bottom: every z-edge has
  // length 0, so its patch welds flat and is dropped, whatever the signs.
  std::vector<float> v = {1, -1, -1, -1, 1, -1, -1, -1};
  const Grid<3> g = *MakeGrid<3>({2, 2, 2}, v);
  Elements<3> e;
  e.dims = g.dims;
  e.corners.push_back({0, 1, 2, 3, 0, 1, 2, 3});
  auto mesh = ExtractElements(g, {}, e, 0.0);
  ASSERT_OK(mesh);
  EXPECT_TRUE(mesh->simplices.empty());
  // The same cube uncontracted has a patch.
  e.corners[0] = {0, 1, 2, 3, 4, 5, 6, 7};
  mesh = ExtractElements(g, {}, e, 0.0);
  ASSERT_OK(mesh);
  EXPECT_FALSE(mesh->simplices.empty());
}

TEST(Monotonicity, BlockTableAgreesWithTheDefinition) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const Grid<3> g = RandomField<3>(rng, 5, 19, trial % 4 * 0.1);
    const Band band = trial % 2 ? Band::Of(0.0) : Band{-0.1, 0.1};
    const BandFlags<3> flags = ComputeBandFlags(g, band, 0, {});
    BlockMonotonicity<3> mono;
    const int block = 8;
    for (int32_t bz = 0; bz < g.dims[2] - 1; bz += block) {
      for (int32_t bx = 0; bx < g.dims[0] - 1; bx += block) {
        mono.Load(flags, {bx, 0, bz}, block);
        // Every dyadic box of the block that fits the grid.
        for (int lx = 1; lx <= block; lx *= 2) {
          for (int ly = 1; ly <= block; ly *= 2) {
            for (int lz = 1; lz <= block; lz *= 2) {
              for (int x = 0; x + lx <= mono.extent()[0]; x += lx) {
                for (int y = 0; y + ly <= mono.extent()[1]; y += ly) {
                  for (int z = 0; z + lz <= mono.extent()[2]; z += lz) {
                    const Box<3> b{{bx + x, y, bz + z}, {bx + x + lx, y + ly, bz + z + lz}};
                    ASSERT_EQ(mono.BoxFlags(b), ReferenceFaceFlags<3>(flags, b.lo, b.hi));
                    ASSERT_EQ(mono.HasMP(b), ReferenceHasMP<3>(flags, b.lo, b.hi))
                        << "trial " << trial << " box " << b.lo[0] << "," << b.lo[1] << "," << b.lo[2];
                  }
                }
              }
            }
          }
        }
      }
    }
  }
}

TEST(Monotonicity, AgreesWithTheDefinitionIn4D) {
  std::mt19937_64 rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    const Grid<4> g = RandomField<4>(rng, 3, 9, 0.1);
    const BandFlags<4> flags = ComputeBandFlags(g, Band::Of(0.0), 0, {});
    BlockMonotonicity<4> mono;
    mono.Load(flags, {0, 0, 0, 0}, 4);
    for (int s = 1; s <= 4; s *= 2) {
      for (int t = 1; t <= 4; t *= 2) {
        Box<4> b{{0, 0, 0, 0}, {s, t, s, t}};
        bool fits = true;
        for (int a = 0; a < 4; ++a) fits &= b.hi[a] <= mono.extent()[a];
        if (!fits) continue;
        EXPECT_EQ(mono.BoxFlags(b), ReferenceFaceFlags<4>(flags, b.lo, b.hi));
        EXPECT_EQ(mono.HasMP(b), ReferenceHasMP<4>(flags, b.lo, b.hi));
      }
    }
  }
}

// HasMPFlipped (word operations over the box's rows) against HasMPWith (the
// definition, edge by edge) on random boxes with random flips.
template <int D>
void ExpectFlippedMPAgreesWithTheDefinition(uint64_t seed, int trials, int64_t max_size) {
  std::mt19937_64 rng(seed);
  int with = 0, without = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const Grid<D> g = RandomField<D>(rng, 3, max_size, 0.1);
    const BandFlags<D> flags = ComputeBandFlags(g, Band::Of(0.0), 0, {});
    VertexSet flips(g.num_vertices());
    const double share = std::uniform_real_distribution<double>(0, 0.1)(rng);
    for (int64_t v = 0; v < g.num_vertices(); ++v) {
      if (std::bernoulli_distribution(share)(rng)) flips.Insert(v);
    }
    const auto plus = [&](const Coord<D>& p) {
      std::array<int64_t, D - 1> q{};
      for (int a = 1; a < D; ++a) q[a - 1] = p[a];
      return flags.lo.Get(flags.lo.RowIndex(q), p[0]) != flips.Contains(VertexId<D>(g.dims, p));
    };
    BlockMonotonicity<D> mono;
    for (int k = 0; k < 20; ++k) {
      Box<D> b;
      for (int a = 0; a < D; ++a) {
        b.lo[a] = std::uniform_int_distribution<int32_t>(0, static_cast<int32_t>(g.dims[a] - 2))(rng);
        b.hi[a] = std::uniform_int_distribution<int32_t>(b.lo[a] + 1, static_cast<int32_t>(g.dims[a] - 1))(rng);
      }
      const bool mp = HasMPWith<D>(b.lo, b.hi, plus);
      ASSERT_EQ(mono.HasMPFlipped(flags.lo, flips, b), mp) << "trial " << trial << " box " << k;
      (mp ? with : without) += 1;
    }
  }
  EXPECT_GT(with, trials);  // both answers occur often
  EXPECT_GT(without, trials);
}

TEST(Monotonicity, FlippedLabelsAgreeWithTheDefinition) {
  ExpectFlippedMPAgreesWithTheDefinition<3>(14, 100, 20);
  ExpectFlippedMPAgreesWithTheDefinition<4>(15, 40, 8);
}

TEST(Monotonicity, MPBoxWithUniformCornersIsUniformInside) {
  // DESIGN.md §2.1: the fact that lets extraction skip such boxes.
  std::mt19937_64 rng(13);
  int checked = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Grid<3> g = RandomField<3>(rng, 9, 17, 0.2);
    const BandFlags<3> flags = ComputeBandFlags(g, Band::Of(0.0), 0, {});
    auto p = ComputePartition(g, flags, {});
    ASSERT_OK(p);
    for (const auto& b : p->boxes) {
      if (b.is_unit()) continue;
      auto label = [&](const Coord<3>& v) { return flags.lo.Get(flags.lo.RowIndex({v[1], v[2]}), v[0]); };
      const bool first = label(b.lo);
      bool uniform_corners = true;
      for (int c = 0; c < 8; ++c) uniform_corners &= label(b.corner(c)) == first;
      if (!uniform_corners) continue;
      ++checked;
      for (int32_t z = b.lo[2]; z <= b.hi[2]; ++z) {
        for (int32_t y = b.lo[1]; y <= b.hi[1]; ++y) {
          for (int32_t x = b.lo[0]; x <= b.hi[0]; ++x) ASSERT_EQ(label({x, y, z}), first);
        }
      }
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Cleanup, SmallComponentsOfBothSignsChangeSign) {
  // A 9^3 field at -1 with one + vertex, and a + block of 3^3 holding one - vertex.
  std::vector<float> v(9 * 9 * 9, -1.0f);
  auto at = [](int x, int y, int z) { return static_cast<size_t>(x + 9 * (y + 9 * z)); };
  v[at(1, 1, 1)] = 2.0f;
  for (int z = 4; z < 7; ++z) {
    for (int y = 4; y < 7; ++y) {
      for (int x = 4; x < 7; ++x) v[at(x, y, z)] = 3.0f;
    }
  }
  v[at(5, 5, 5)] = -5.0f;
  const Grid<3> g = *MakeGrid<3>({9, 9, 9}, v);
  auto overlay = RemoveSmallComponents(g, Band::Of(0.0), 2);
  ASSERT_OK(overlay);
  ASSERT_EQ(overlay->size(), 2u);
  EXPECT_LE(overlay->Value(g, static_cast<int64_t>(at(1, 1, 1))), 0.0);  // took its neighbours' -1
  EXPECT_GT(overlay->Value(g, static_cast<int64_t>(at(5, 5, 5))), 0.0);  // took its neighbours' 3
  EXPECT_EQ(overlay->Value(g, static_cast<int64_t>(at(4, 4, 4))), 3.0);  // untouched
  // The block's 26 + vertices survive a size of 26, not 27 (its hole then
  // joins the outside and is no component of its own).
  EXPECT_EQ(RemoveSmallComponents(g, Band::Of(0.0), 26)->size(), 2u);
  EXPECT_EQ(RemoveSmallComponents(g, Band::Of(0.0), 27)->size(), 1u + 26u);
  EXPECT_TRUE(RemoveSmallComponents(g, Band::Of(0.0), 1)->empty());
  // With the cleanup the adaptive surface has one component, not two.
  auto iso = ExtractIsosurface(g, {.isovalue = 0.0, .min_component = 2});
  ASSERT_OK(iso);
  EXPECT_EQ(AnalyzeMesh(iso->mesh).components, 1);
}

TEST(AdaptiveStages, CachedPartitionServesEveryIsovalueInTheBand) {
  std::mt19937_64 rng(21);
  const Grid<3> g = RandomField<3>(rng, 20, 30, 0.05);
  const Band band{-0.1, 0.1};
  StageSeconds seconds;
  auto flags = PrepareBand(g, band, 0, &seconds);
  ASSERT_OK(flags);
  auto elements = PreparePartition(g, *flags, {}, &seconds);
  ASSERT_OK(elements);
  EXPECT_GT(elements->memory_bytes(), 0u);
  EXPECT_GT(flags->memory_bytes(), 0u);
  for (double iso : {-0.1, -0.03, 0.0, 0.07, 0.1}) {
    auto cached = ExtractAdaptive(g, *flags, *elements, iso, {}, &seconds);
    ASSERT_OK(cached);
    auto cold = ExtractIsosurface(g, {.isovalue = iso, .band = band});
    ASSERT_OK(cold);
    EXPECT_EQ(cached->simplices, cold->mesh.simplices);
    EXPECT_EQ(cached->positions, cold->mesh.positions);
    ExpectCrackFree(AnalyzeMesh(*cached));
  }
  auto outside = ExtractAdaptive(g, *flags, *elements, 0.2, {}, &seconds);
  EXPECT_EQ(outside.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(outside.status().message().find("outside the band"), std::string::npos);
}

TEST(AdaptiveStages, SameMeshForAnyThreadCount) {
  std::mt19937_64 rng(22);
  const Grid<3> g = RandomField<3>(rng, 30, 40, 0.1);
  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
    return ExtractIsosurface(g, {.isovalue = 0.0, .normals = true});
  };
  auto one = run(1), two = run(2);
  ASSERT_OK(one);
  ASSERT_OK(two);
  EXPECT_EQ(one->mesh.positions, two->mesh.positions);
  EXPECT_EQ(one->mesh.normals, two->mesh.normals);
  EXPECT_EQ(one->mesh.simplices, two->mesh.simplices);
}

TEST(AdaptiveStages, RoiStaysAtFullResolutionAndBadRequestsFail) {
  auto volume = ParseSyntheticSpec("synth:sphere:32");
  const Grid<3>& g = std::get<Grid<3>>(*volume);
  IsosurfaceRequest request{.isovalue = 0.5, .roi_lo = {0, 0, 0}, .roi_hi = {31, 31, 31}};
  auto roi = ExtractIsosurface(g, request);
  ASSERT_OK(roi);
  auto full = ExtractIsosurface(g, {.isovalue = 0.5, .full = true});
  EXPECT_EQ(roi->mesh.simplices.size(), full->mesh.simplices.size());
  auto adaptive = ExtractIsosurface(g, {.isovalue = 0.5});
  EXPECT_LT(adaptive->mesh.simplices.size(), full->mesh.simplices.size() / 2);

  const auto code = [&](IsosurfaceRequest r) { return ExtractIsosurface(g, r).status().code(); };
  EXPECT_EQ(code({.isovalue = 0.5, .band = Band{0.6, 0.7}}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .max_box = 6}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .max_box = 64}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .ratio = 0}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .roi_lo = {0, 0, 0}, .roi_hi = {40, 5, 5}}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .roi_lo = {5, 5, 5}, .roi_hi = {5, 9, 9}}), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code({.isovalue = 0.5, .roi_lo = {0, 0}, .roi_hi = {5, 5}}), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace ariso
