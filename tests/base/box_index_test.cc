// The box index (box_index.h) against a plain array of owners.
#include "ariso/base/box_index.h"

#include <algorithm>
#include <map>
#include <random>

#include <gtest/gtest.h>

namespace ariso {
namespace {

// Sorted, each once.
std::vector<int32_t> Distinct(std::vector<int32_t> ids) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

// The boxes other than `self` owning a cube of the shell one cube thick
// around `b`, by asking the owner of each: what ForEachNeighbour must give.
template <int D>
std::vector<int32_t> ShellOwners(const BoxIndex<D>& index, const Box<D>& b, int32_t self) {
  std::vector<int32_t> out;
  Coord<D> shell_lo;
  for (int a = 0; a < D; ++a) shell_lo[a] = b.lo[a] - 1;
  ForEachIn(shell_lo, PastEnd(b.hi), [&](const Coord<D>& q) {
    bool shell = false;
    for (int a = 0; a < D; ++a) shell |= q[a] < b.lo[a] || q[a] >= b.hi[a];
    const int32_t o = index.Owner(q);
    if (shell && o >= 0 && o != self) out.push_back(o);
  });
  return Distinct(std::move(out));
}

template <int D>
std::vector<int32_t> Neighbours(const BoxIndex<D>& index, const Box<D>& b, int32_t self) {
  std::vector<int32_t> out;
  index.ForEachNeighbour(b, self, [&](int32_t n) { out.push_back(n); });
  return Distinct(std::move(out));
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
    // Neighbours of each box, against the cubes around it.
    for (size_t id = 0; id < boxes.size(); ++id) {
      const auto self = static_cast<int32_t>(id);
      ASSERT_EQ(Neighbours(index, boxes[id], self), ShellOwners(index, boxes[id], self))
          << "trial " << trial << " box " << id;
    }
  }
}

TEST(BoxIndex, AgreesWithAnArrayOfOwners) {
  ExpectIndexAgreesWithAnArray<3>(21, 60, 40);
  ExpectIndexAgreesWithAnArray<4>(22, 20, 14);
}

// A block's cells name its boxes by their place in the block's list of ids
// (1 byte a cube, 2 once its standing boxes outgrow 256): more boxes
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
  int32_t next = 0;
  const auto assign = [&](const Box<D>& b) {
    const int32_t id = next++;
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
    const Box<D> cube{mid, PastEnd(mid)};
    const int32_t self = index.Owner(mid);
    EXPECT_EQ(Neighbours(index, cube, self), ShellOwners(index, cube, self)) << step;
  };
  Box<D> all;
  all.hi.fill(static_cast<int32_t>(dims[0] - 1));
  assign(all);
  Box<D> block0;
  block0.hi.fill(8);
  const auto unit_cubes_of_block0 = [&] { ForEachCube(block0, [&](const Coord<D>& c) { assign({c, PastEnd(c)}); }); };
  unit_cubes_of_block0();
  check("unit cubes");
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
