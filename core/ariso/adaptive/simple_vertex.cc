#include "ariso/adaptive/simple_vertex.h"

#include <algorithm>
#include <bit>
#include <bitset>
#include <numeric>
#include <utility>
#include <vector>

#include "ariso/base/cube.h"
#include "ariso/base/grid_index.h"
#include "ariso/base/iso_table.h"

namespace ariso {
namespace {

// The star of v: the 3^D grid vertices around it, numbered x fastest
// (offsets -1, 0, 1 along each axis), and its grid edges, each named by
// its lower end and its axis (end * D + axis): a patch vertex.
template <int D>
constexpr int kStarEdges = (D == 3 ? 27 : 81) * D;
using StarEdge = uint16_t;

struct Component {
  std::vector<StarEdge> boundary;  // its vertices not on an edge at v, sorted
  int64_t euler = 0;
  auto operator<=>(const Component&) const = default;
};

// The coordinates of grid vertex v and the grid's strides.
template <int D>
std::pair<std::array<int64_t, D>, std::array<int64_t, D>> CoordsAndStrides(const std::array<int64_t, D>& dims,
                                                                           int64_t v) {
  std::array<int64_t, D> stride{};
  int64_t s = 1;
  for (int a = 0; a < D; ++a) {
    stride[a] = s;
    s *= dims[a];
  }
  return {CoordsOf<int64_t>(dims, v), stride};
}

// The components of the patches of the cubes around v, with v's sign `v_plus`.
template <int D>
std::vector<Component> StarComponents(const std::array<int64_t, D>& dims, int64_t v,
                                      absl::FunctionRef<bool(int64_t)> plus, bool v_plus) {
  const auto [at, stride] = CoordsAndStrides<D>(dims, v);
  std::array<int, D> step{};  // along each axis, in the star's numbering
  int centre = 0;
  for (int a = 0, s = 1; a < D; ++a, s *= 3) {
    step[static_cast<size_t>(a)] = s;
    centre += s;
  }
  std::vector<std::array<StarEdge, D>> simplices;
  std::bitset<kStarEdges<D>> used;
  for (int d = 0; d < (1 << D); ++d) {
    int64_t base = v;
    int local = centre;  // the cube's lowest corner in the star
    bool inside = true;
    for (int a = 0; a < D; ++a) {
      const int64_t lo = at[a] - (d >> a & 1);
      inside &= lo >= 0 && lo + 1 < dims[a];
      base -= (d >> a & 1) * stride[a];
      local -= (d >> a & 1) * step[static_cast<size_t>(a)];
    }
    if (!inside) continue;
    uint32_t labels = 0;
    for (int c = 0; c < (1 << D); ++c) {
      int64_t id = base;
      for (int a = 0; a < D; ++a) id += (c >> a & 1) * stride[a];
      labels |= static_cast<uint32_t>(id == v ? v_plus : plus(id)) << c;
    }
    const IsoPatch<D> patch = LookupPatch<D>(labels);
    for (uint32_t k = 0; k < patch.size; ++k) {
      std::array<StarEdge, D> simplex;
      for (int j = 0; j < D; ++j) {
        const CubeEdge& e = CubeEdges<D>()[patch.simplex(k)[j]];
        int end = local;
        for (int a = 0; a < D; ++a) end += (e.lo >> a & 1) * step[static_cast<size_t>(a)];
        simplex[static_cast<size_t>(j)] = static_cast<StarEdge>(end * D + e.axis);
        used.set(simplex[static_cast<size_t>(j)]);
      }
      std::sort(simplex.begin(), simplex.end());
      simplices.push_back(simplex);
    }
  }
  // Vertices (the star edges in use, in order), joined into components by
  // the simplices.
  std::array<uint16_t, kStarEdges<D>> index;
  std::vector<StarEdge> keys;
  for (int e = 0; e < kStarEdges<D>; ++e) {
    if (!used.test(static_cast<size_t>(e))) continue;
    index[static_cast<size_t>(e)] = static_cast<uint16_t>(keys.size());
    keys.push_back(static_cast<StarEdge>(e));
  }
  std::vector<size_t> parent(keys.size());
  std::iota(parent.begin(), parent.end(), size_t{0});
  const auto find = [&](size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& simplex : simplices) {
    for (int j = 1; j < D; ++j) parent[find(index[simplex[static_cast<size_t>(j)]])] = find(index[simplex[0]]);
  }
  std::vector<size_t> roots;
  for (size_t i = 0; i < keys.size(); ++i) roots.push_back(find(i));
  std::sort(roots.begin(), roots.end());
  roots.erase(std::unique(roots.begin(), roots.end()), roots.end());
  std::vector<Component> out(roots.size());
  const auto component = [&](size_t i) -> Component& {
    return out[static_cast<size_t>(std::lower_bound(roots.begin(), roots.end(), find(i)) - roots.begin())];
  };
  // Euler characteristic per component: distinct faces of every size (a
  // face of k vertices counts (-1)^(k+1)). The vertices are distinct; the
  // larger faces, as sorted vertex indices packed into 16 bits per vertex
  // (index + 1; 0: none) of one word, are told apart in an open-addressing
  // table of twice their count (sorting them took most of a 4D test).
  static_assert(D <= 4);
  size_t slots = 16;
  while (slots < 2 * simplices.size() * ((1u << D) - 1 - D)) slots *= 2;
  std::vector<uint64_t> seen(slots, 0);
  for (const auto& simplex : simplices) {
    std::array<uint64_t, D> ids{};
    for (int j = 0; j < D; ++j) ids[static_cast<size_t>(j)] = index[simplex[static_cast<size_t>(j)]] + 1;
    for (unsigned subset = 1; subset < (1u << D); ++subset) {
      if (std::has_single_bit(subset)) continue;
      uint64_t face = 0;  // ids are sorted (keys were): so is the packed face
      for (int j = 0; j < D; ++j) {
        if (subset >> j & 1) face = face << 16 | ids[static_cast<size_t>(j)];
      }
      size_t h = static_cast<size_t>((face * 0x9E3779B97F4A7C15ull) >> 32) & (slots - 1);
      while (seen[h] != 0 && seen[h] != face) h = (h + 1) & (slots - 1);
      if (seen[h] == face) continue;
      seen[h] = face;
      component(static_cast<size_t>((face & 0xFFFF) - 1)).euler += std::popcount(subset) % 2 == 1 ? 1 : -1;
    }
  }
  for (size_t i = 0; i < keys.size(); ++i) {
    Component& c = component(i);
    ++c.euler;
    const int lower = keys[i] / D, axis = keys[i] % D;
    if (lower != centre && lower + step[static_cast<size_t>(axis)] != centre) c.boundary.push_back(keys[i]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

template <int D>
bool IsSimpleVertex(const std::array<int64_t, D>& dims, int64_t v, absl::FunctionRef<bool(int64_t)> plus) {
  return StarComponents<D>(dims, v, plus, true) == StarComponents<D>(dims, v, plus, false);
}

template <int D>
bool SimpleVertexTest<D>::operator()(const std::array<int64_t, D>& dims, int64_t v,
                                     absl::FunctionRef<bool(int64_t)> plus) {
  Pattern pattern{};
  const auto [at, stride] = CoordsAndStrides<D>(dims, v);
  int total = 1;
  for (int a = 0; a < D; ++a) total *= 3;
  for (int code = 0, bit = 0; code < total; ++code) {
    int64_t id = v;
    bool inside = true, centre = true;
    for (int a = 0, c = code; a < D; ++a, c /= 3) {
      const int d = c % 3 - 1;
      centre &= d == 0;
      inside &= at[a] + d >= 0 && at[a] + d < dims[a];
      id += d * stride[a];
    }
    if (centre) continue;
    const uint64_t two = inside ? (plus(id) ? 1u : 0u) : 2u;
    pattern[static_cast<size_t>(bit / 64)] |= two << (bit % 64);
    bit += 2;
  }
  const auto [it, fresh] = known_.try_emplace(pattern, false);
  if (fresh) it->second = IsSimpleVertex<D>(dims, v, plus);
  return it->second;
}

template class SimpleVertexTest<3>;
template class SimpleVertexTest<4>;
template bool IsSimpleVertex<3>(const std::array<int64_t, 3>&, int64_t, absl::FunctionRef<bool(int64_t)>);
template bool IsSimpleVertex<4>(const std::array<int64_t, 4>&, int64_t, absl::FunctionRef<bool(int64_t)>);

}  // namespace ariso
