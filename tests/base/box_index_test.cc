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
// (1 byte a cube, 2 once more than 255 boxes stand in it): more boxes
// assigned in one block than a cell can count (boxes halved again and
// again) make the block drop the ids no cell names.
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
    if (id % 65521 == 0 || id == 65535 || id == 65536 || id == 65537 || (id >= 250 && id <= 262)) check(id);
  }
  check(200000);
}

// A block where every cube is a box of its own (512 standing at once, past
// the 256 a byte names), then one box over all of it, then unit cubes
// again: the owners and neighbours follow each step, in 3D and 4D.
template <int D>
void ExpectUnitCubesPastAByte() {
  std::array<int64_t, D> dims;
  dims.fill(18);  // 2^D blocks of 8^D cubes, and a part block on each axis
  BoxIndex<D> index(dims);
  std::map<Coord<D>, int32_t> owner;
  std::vector<Box<D>> boxes;
  const auto assign = [&](const Box<D>& b) {
    const auto id = static_cast<int32_t>(boxes.size());
    boxes.push_back(b);
    index.Assign(b, id);
    ForEachCube(b, [&](const Coord<D>& c) { owner[c] = id; });
  };
  const auto check = [&](const char* step) {
    Coord<D> lo{}, end;
    for (int a = 0; a < D; ++a) end[a] = static_cast<int32_t>(dims[a] - 1);
    ForEachIn(lo, end, [&](const Coord<D>& c) {
      const auto it = owner.find(c);
      ASSERT_EQ(index.Owner(c), it == owner.end() ? -1 : it->second) << step;
    });
    // The neighbours of a unit cube in the middle of block 0, against its shell.
    Coord<D> mid;
    mid.fill(3);
    const int32_t self = index.Owner(mid);
    std::vector<int32_t> want, got;
    Coord<D> shell_lo, shell_end;
    for (int a = 0; a < D; ++a) {
      shell_lo[a] = mid[a] - 1;
      shell_end[a] = mid[a] + 2;
    }
    ForEachIn(shell_lo, shell_end, [&](const Coord<D>& q) {
      if (q != mid && index.Owner(q) != self) want.push_back(index.Owner(q));
    });
    Box<D> cube;
    for (int a = 0; a < D; ++a) {
      cube.lo[a] = mid[a];
      cube.hi[a] = mid[a] + 1;
    }
    index.ForEachNeighbour(cube, self, [&](int32_t n) { got.push_back(n); });
    for (auto* v : {&want, &got}) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    EXPECT_EQ(got, want) << step;
  };
  Box<D> all;
  for (int a = 0; a < D; ++a) {
    all.lo[a] = 0;
    all.hi[a] = static_cast<int32_t>(dims[a] - 1);
  }
  assign(all);
  const auto unit_cubes_of_block0 = [&] {
    Coord<D> lo{}, end;
    end.fill(8);
    ForEachIn(lo, end, [&](const Coord<D>& c) {
      Box<D> b;
      for (int a = 0; a < D; ++a) {
        b.lo[a] = c[a];
        b.hi[a] = c[a] + 1;
      }
      assign(b);
    });
  };
  unit_cubes_of_block0();
  check("unit cubes");
  Box<D> block0;
  for (int a = 0; a < D; ++a) {
    block0.lo[a] = 0;
    block0.hi[a] = 8;
  }
  assign(block0);
  check("one box over the block");
  unit_cubes_of_block0();
  check("unit cubes again");
}

TEST(BoxIndex, ABlockOfUnitCubesPastWhatAByteNamesKeepsItsOwners) {
  ExpectUnitCubesPastAByte<3>();
  ExpectUnitCubesPastAByte<4>();
}

}  // namespace
}  // namespace ariso
