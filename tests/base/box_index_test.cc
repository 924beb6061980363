// The box index (box_index.h) against a plain array of owners.
#include "ariso/base/box_index.h"

#include <algorithm>
#include <map>
#include <random>

#include <gtest/gtest.h>

namespace ariso {
namespace {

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
      ForEachCube(b, [&](const Coord<D>& c) { owner[c] = id; });
    }
    const auto expected = [&](const Coord<D>& c) {
      const auto it = owner.find(c);
      return it == owner.end() ? -1 : it->second;
    };
    // Every cube, and one step outside the grid.
    Coord<D> outside_lo, outside_end;
    for (int a = 0; a < D; ++a) {
      outside_lo[a] = -1;
      outside_end[a] = static_cast<int32_t>(dims[a]);
    }
    ForEachIn(outside_lo, outside_end, [&](const Coord<D>& c) {
      bool inside = true;
      for (int a = 0; a < D; ++a) inside &= c[a] >= 0 && c[a] < dims[a] - 1;
      EXPECT_EQ(index.Owner(c), inside ? expected(c) : -1) << "trial " << trial;
    });
    // Neighbours of each box that still owns a cube, against the cubes
    // around it.
    std::vector<int32_t> got;
    for (size_t id = 0; id < boxes.size(); ++id) {
      const Box<D>& b = boxes[id];
      std::vector<int32_t> want;
      Coord<D> shell_lo;
      for (int a = 0; a < D; ++a) shell_lo[a] = b.lo[a] - 1;
      ForEachIn(shell_lo, PastEnd(b.hi), [&](const Coord<D>& q) {
        bool shell = false;
        for (int a = 0; a < D; ++a) shell |= q[a] < b.lo[a] || q[a] >= b.hi[a];
        const int32_t o = index.Owner(q);
        if (shell && o >= 0 && o != static_cast<int32_t>(id)) want.push_back(o);
      });
      std::sort(want.begin(), want.end());
      want.erase(std::unique(want.begin(), want.end()), want.end());
      got.clear();
      index.ForEachNeighbour(b, static_cast<int32_t>(id), [&](int32_t n) { got.push_back(n); });
      std::sort(got.begin(), got.end());
      got.erase(std::unique(got.begin(), got.end()), got.end());
      ASSERT_EQ(got, want) << "trial " << trial << " box " << id;
    }
  }
}

TEST(BoxIndex, AgreesWithAnArrayOfOwners) {
  ExpectIndexAgreesWithAnArray<3>(21, 60, 40);
  ExpectIndexAgreesWithAnArray<4>(22, 20, 14);
}

// A block's cells name its boxes by their place in the block's list of ids
// (2 bytes a cube): more boxes assigned in one block than a cell can count
// (boxes halved again and again) make the block drop the ids no cell names.
TEST(BoxIndex, ABlockAssignedMoreBoxesThanACellCountsKeepsItsOwners) {
  std::mt19937_64 rng(23);
  const std::array<int64_t, 3> dims{9, 9, 9};  // one block of 8^3 cubes
  BoxIndex<3> index(dims);
  std::vector<int32_t> owner(512, -1);
  const auto check = [&](int32_t assigned) {
    for (int32_t z = 0; z < 8; ++z) {
      for (int32_t y = 0; y < 8; ++y) {
        for (int32_t x = 0; x < 8; ++x) {
          ASSERT_EQ(index.Owner({x, y, z}), owner[static_cast<size_t>(x + 8 * (y + 8 * z))])
              << "cube " << x << "," << y << "," << z << " after " << assigned << " boxes";
        }
      }
    }
  };
  for (int32_t id = 0; id < 200000; ++id) {
    Box<3> b;
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = std::uniform_int_distribution<int32_t>(0, 7)(rng);
      b.hi[a] = std::min(8, b.lo[a] + std::uniform_int_distribution<int32_t>(1, 3)(rng));
    }
    index.Assign(b, id);
    ForEachCube(b, [&](const Coord<3>& c) { owner[static_cast<size_t>(c[0] + 8 * (c[1] + 8 * c[2]))] = id; });
    if (id % 65521 == 0 || id == 65535 || id == 65536 || id == 65537) check(id);
  }
  check(200000);
}

}  // namespace
}  // namespace ariso
