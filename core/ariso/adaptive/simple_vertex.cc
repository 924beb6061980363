#include "ariso/adaptive/simple_vertex.h"

#include <algorithm>
#include <bit>
#include <numeric>
#include <utility>
#include <vector>

#include "ariso/base/cube.h"
#include "ariso/base/grid_index.h"
#include "ariso/base/iso_table.h"

namespace ariso {
namespace {

using Key = std::pair<int64_t, int64_t>;  // a grid edge u < w: a patch vertex

struct Component {
  std::vector<Key> boundary;  // its vertices not on an edge at v, sorted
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
  std::vector<std::array<Key, D>> simplices;
  for (int d = 0; d < (1 << D); ++d) {
    int64_t base = v;
    bool inside = true;
    for (int a = 0; a < D; ++a) {
      const int64_t lo = at[a] - (d >> a & 1);
      inside &= lo >= 0 && lo + 1 < dims[a];
      base -= (d >> a & 1) * stride[a];
    }
    if (!inside) continue;
    std::array<int64_t, (1 << D)> corner{};
    uint32_t labels = 0;
    for (int c = 0; c < (1 << D); ++c) {
      int64_t id = base;
      for (int a = 0; a < D; ++a) id += (c >> a & 1) * stride[a];
      corner[static_cast<size_t>(c)] = id;
      labels |= static_cast<uint32_t>(id == v ? v_plus : plus(id)) << c;
    }
    const IsoPatch<D> patch = LookupPatch<D>(labels);
    for (uint32_t k = 0; k < patch.size; ++k) {
      std::array<Key, D> simplex;
      for (int j = 0; j < D; ++j) {
        const CubeEdge& e = CubeEdges<D>()[patch.simplex(k)[j]];
        const int64_t p = corner[e.lo], q = corner[e.hi];
        simplex[static_cast<size_t>(j)] = {std::min(p, q), std::max(p, q)};
      }
      std::sort(simplex.begin(), simplex.end());
      simplices.push_back(simplex);
    }
  }
  // Vertices, joined into components by the simplices.
  std::vector<Key> keys;
  for (const auto& simplex : simplices) keys.insert(keys.end(), simplex.begin(), simplex.end());
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  const auto index = [&](const Key& k) {
    return static_cast<size_t>(std::lower_bound(keys.begin(), keys.end(), k) - keys.begin());
  };
  std::vector<size_t> parent(keys.size());
  std::iota(parent.begin(), parent.end(), size_t{0});
  const auto find = [&](size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& simplex : simplices) {
    for (int j = 1; j < D; ++j) parent[find(index(simplex[static_cast<size_t>(j)]))] = find(index(simplex[0]));
  }
  // Euler characteristic per component: distinct faces of every size, as
  // sorted vertex indices (a face of k vertices counts (-1)^(k+1)), each
  // packed into 16 bits per vertex (index + 1; 0: none) of one word: a
  // star has far fewer than 2^16 vertices.
  static_assert(D <= 4);
  std::vector<uint64_t> faces;
  faces.reserve(simplices.size() * ((1u << D) - 1));
  for (const auto& simplex : simplices) {
    std::array<uint64_t, D> ids{};
    for (int j = 0; j < D; ++j) ids[static_cast<size_t>(j)] = index(simplex[static_cast<size_t>(j)]) + 1;
    for (unsigned subset = 1; subset < (1u << D); ++subset) {
      uint64_t face = 0;  // ids are sorted (keys were): so is the packed face
      for (int j = 0; j < D; ++j) {
        if (subset >> j & 1) face = face << 16 | ids[static_cast<size_t>(j)];
      }
      faces.push_back(face);
    }
  }
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  std::vector<size_t> roots;
  for (size_t i = 0; i < keys.size(); ++i) roots.push_back(find(i));
  std::sort(roots.begin(), roots.end());
  roots.erase(std::unique(roots.begin(), roots.end()), roots.end());
  std::vector<Component> out(roots.size());
  const auto slot = [&](size_t root) {
    return static_cast<size_t>(std::lower_bound(roots.begin(), roots.end(), root) - roots.begin());
  };
  for (const uint64_t f : faces) {
    const int size = (64 - std::countl_zero(f) + 15) / 16;
    out[slot(find(static_cast<size_t>((f & 0xFFFF) - 1)))].euler += size % 2 == 1 ? 1 : -1;
  }
  for (size_t i = 0; i < keys.size(); ++i) {
    if (keys[i].first != v && keys[i].second != v) out[slot(find(i))].boundary.push_back(keys[i]);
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
