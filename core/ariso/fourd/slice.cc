#include "ariso/fourd/slice.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/str_cat.h"

namespace ariso {
namespace {

uint64_t PointKey(uint32_t u, uint32_t v) { return static_cast<uint64_t>(std::min(u, v)) << 32 | std::max(u, v); }

// A cut point: on the tet-mesh edge from vertex `below` to vertex `above`;
// `at` says which end, if any, lies exactly at w = t (0 below, 1 above).
struct Corner {
  uint32_t below, above;
  int8_t at = -1;
  uint32_t at_index = 0;  // the number of AtVertex() among the vertices at w = t
  uint32_t AtVertex() const { return at == 0 ? below : above; }
};

// The cut of one tetrahedron: a triangle or a quad, in cyclic order,
// oriented as the boundary of the part below the hyperplane.
struct Cut {
  Corner corners[4];
  int size;
};

// Which side of the hyperplane a vertex is on (see slice.h).
struct Side {
  double t;
  bool inclusive;  // below means w <= t (the first frame), else w < t
  bool Below(float w) const { return inclusive ? w <= t : w < t; }
};

// The boundary orientation of the cut of (v0, v1, v2, v3), whose vertex i is
// below when bit i of `below` is set. One vertex alone on its side, i: the
// triangle of the points on its three edges, in the order of the other
// vertices, is the face opposite i of the small tetrahedron at i (which has
// the orientation of the tet), so it carries the sign (-1)^i, negated when the
// small tetrahedron is the part above. Two and two, below {a, b}, above
// {c, d}: (p_ac, p_ad, p_bd, p_bc) is positive for the tetrahedron (a, b, c,
// d) (worked out on the reference tetrahedron with w = (0, 0, 1, 1)), so it
// carries the parity of that permutation.
Cut CutOf(const Simplex<4>& tet, unsigned below, const std::array<bool, 4>& at_t) {
  // The cut point on the edge from below vertex b to above vertex a.
  auto point = [&](int b, int a) {
    return Corner{tet[b], tet[a], static_cast<int8_t>(at_t[a] ? 1 : at_t[b] ? 0 : -1), 0};
  };
  Cut cut{};
  const int count = std::popcount(below);
  if (count == 1 || count == 3) {
    const bool lone_below = count == 1;
    int lone = 0;
    while (((below >> lone) & 1u) != (lone_below ? 1u : 0u)) ++lone;
    int n = 0;
    for (int j = 0; j < 4; ++j) {
      if (j == lone) continue;
      cut.corners[n++] = lone_below ? point(lone, j) : point(j, lone);
    }
    cut.size = 3;
    const bool positive = (lone % 2 == 0) == lone_below;
    if (!positive) std::swap(cut.corners[1], cut.corners[2]);
    return cut;
  }
  int b[2], a[2], nb = 0, na = 0;
  for (int i = 0; i < 4; ++i) ((below >> i) & 1u ? b[nb++] : a[na++]) = i;
  const int perm[4] = {b[0], b[1], a[0], a[1]};
  int inversions = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) inversions += perm[i] > perm[j];
  }
  cut.corners[0] = point(b[0], a[0]);
  cut.corners[1] = point(b[0], a[1]);
  cut.corners[2] = point(b[1], a[1]);
  cut.corners[3] = point(b[1], a[0]);
  cut.size = 4;
  if (inversions % 2 == 1) std::swap(cut.corners[1], cut.corners[3]);
  return cut;
}

// The boundary of the part below has its normal towards larger w; for the
// 4D convention of mesh.h that is the opposite of the 3D one, so every
// triangle is written reversed (checked against 3D extraction in the tests).
constexpr bool kReverse = true;

// The key of a cut point: the edge it lies on, or (v, v) when it is
// collapsed into the vertex v at w = t.
uint64_t KeyOf(const Corner& c, const std::vector<char>& collapsed) {
  if (c.at >= 0 && collapsed[c.at_index]) return PointKey(c.AtVertex(), c.AtVertex());
  return PointKey(c.below, c.above);
}

// The slice of `cuts`: one vertex per distinct key, numbered in the order
// the corners first meet them (`keys` gets the keys in that order), quads
// split along the shorter diagonal, collapsed triangles dropped.
Mesh<3> Weld(const Mesh<4>& mesh, const Side& side, const std::vector<std::vector<Cut>>& cuts,
             const std::vector<char>& collapsed, std::vector<uint64_t>& keys) {
  // Vertices numbered in the order the corners first meet them.
  size_t corners = 0;
  for (const auto& block : cuts) corners += block.size() * 4;
  absl::flat_hash_map<uint64_t, uint32_t> number;
  number.reserve(corners / 3);
  std::vector<uint32_t> ids;
  ids.reserve(corners);
  keys.clear();
  for (const auto& block : cuts) {
    for (const Cut& cut : block) {
      for (int i = 0; i < cut.size; ++i) {
        const auto [it, added] =
            number.try_emplace(KeyOf(cut.corners[i], collapsed), static_cast<uint32_t>(keys.size()));
        if (added) keys.push_back(it->first);
        ids.push_back(it->second);
      }
    }
  }

  Mesh<3> out;
  for (int a = 0; a < 3; ++a) {
    out.grid_dims[a] = mesh.grid_dims[a];
    out.spacing[a] = mesh.spacing[a];
    out.origin[a] = mesh.origin[a];
  }
  const bool normals = !mesh.normals.empty();
  out.positions.resize(keys.size());
  if (normals) out.normals.resize(keys.size());
  tbb::parallel_for(size_t{0}, keys.size(), [&](size_t i) {
    uint32_t u = static_cast<uint32_t>(keys[i] >> 32), v = static_cast<uint32_t>(keys[i]);
    if (!side.Below(mesh.positions[u][3])) std::swap(u, v);  // u below, v above
    const Point<4>& pu = mesh.positions[u];
    const Point<4>& pv = mesh.positions[v];
    // An end at w = t is the point itself (s = 0 or 1 exactly).
    const double s = u == v || pu[3] == side.t ? 0.0
                     : pv[3] == side.t         ? 1.0
                                               : (side.t - pu[3]) / (static_cast<double>(pv[3]) - pu[3]);
    for (int a = 0; a < 3; ++a) {
      out.positions[i][a] = s == 1.0 ? pv[a] : static_cast<float>(pu[a] + s * (static_cast<double>(pv[a]) - pu[a]));
    }
    if (normals) {
      double n[3], len2 = 0;
      for (int a = 0; a < 3; ++a) {
        n[a] = mesh.normals[u][a] + s * (static_cast<double>(mesh.normals[v][a]) - mesh.normals[u][a]);
        len2 += n[a] * n[a];
      }
      const double inv = len2 > 0 ? 1.0 / std::sqrt(len2) : 0.0;
      for (int a = 0; a < 3; ++a) out.normals[i][a] = static_cast<float>(n[a] * inv);
    }
  });

  auto dist2 = [&](uint32_t i, uint32_t j) {
    double d = 0;
    for (int a = 0; a < 3; ++a) {
      const double e = static_cast<double>(out.positions[i][a]) - out.positions[j][a];
      d += e * e;
    }
    return d;
  };
  auto add = [&](uint32_t a, uint32_t b, uint32_t c) {
    if (a == b || b == c || a == c) return;
    out.simplices.push_back(kReverse ? Simplex<3>{a, c, b} : Simplex<3>{a, b, c});
  };
  size_t corner = 0;
  for (const auto& block : cuts) {
    for (const Cut& cut : block) {
      uint32_t q[4];
      for (int i = 0; i < cut.size; ++i) q[i] = ids[corner++];
      if (cut.size == 3) {
        add(q[0], q[1], q[2]);
      } else if (dist2(q[0], q[2]) <= dist2(q[1], q[3])) {
        add(q[0], q[1], q[2]);
        add(q[0], q[2], q[3]);
      } else {
        add(q[1], q[2], q[3]);
        add(q[1], q[3], q[0]);
      }
    }
  }
  return out;
}

// The collapsed vertices (as Mesh<4> vertex ids) on an edge in three or more triangles, on
// an edge in one triangle off the grid border, or on a triangle that another
// one repeats: the collapses that broke the manifold.
std::vector<uint32_t> BrokenCollapses(const Mesh<3>& slice, const std::vector<uint64_t>& keys) {
  const auto collapsed = [&](uint32_t vertex) { return (keys[vertex] >> 32) == (keys[vertex] & 0xFFFFFFFFu); };
  // Only triangles at a collapsed vertex can break anything: every other
  // edge and triangle is as in the slice at t - epsilon.
  std::vector<uint64_t> edges;
  std::vector<std::array<uint32_t, 3>> sorted;
  for (const Simplex<3>& t : slice.simplices) {
    if (!collapsed(t[0]) && !collapsed(t[1]) && !collapsed(t[2])) continue;
    for (int c = 0; c < 3; ++c) edges.push_back(PointKey(t[c], t[(c + 1) % 3]));
    sorted.push_back(t);
    std::sort(sorted.back().begin(), sorted.back().end());
  }
  tbb::parallel_sort(edges.begin(), edges.end());
  tbb::parallel_sort(sorted.begin(), sorted.end());
  auto on_border = [&](uint32_t u, uint32_t v) {
    for (int a = 0; a < 3; ++a) {
      const float hi = static_cast<float>(slice.grid_dims[a] - 1);
      if (slice.grid_dims[a] < 1) continue;
      const float pu = slice.positions[u][a], pv = slice.positions[v][a];
      if ((pu == 0 && pv == 0) || (pu == hi && pv == hi)) return true;
    }
    return false;
  };
  std::vector<uint32_t> broken;
  auto blame = [&](uint32_t vertex) {
    if (collapsed(vertex)) broken.push_back(static_cast<uint32_t>(keys[vertex]));
  };
  for (size_t i = 0; i < edges.size();) {
    size_t j = i + 1;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    const auto u = static_cast<uint32_t>(edges[i] >> 32), v = static_cast<uint32_t>(edges[i]);
    if (j - i >= 3 || (j - i == 1 && !on_border(u, v))) {
      blame(u);
      blame(v);
    }
    i = j;
  }
  for (size_t i = 1; i < sorted.size(); ++i) {
    if (sorted[i] == sorted[i - 1]) {
      for (uint32_t v : sorted[i]) blame(v);
    }
  }
  return broken;
}

}  // namespace

TimeRange TimeRangeOf(const Mesh<4>& mesh) {
  if (mesh.grid_dims[3] < 1) return {};
  return {mesh.origin[3], mesh.origin[3] + mesh.spacing[3] * static_cast<double>(mesh.grid_dims[3] - 1)};
}

SliceIndex IndexForSlicing(const Mesh<4>& mesh) {
  SliceIndex index;
  if (mesh.simplices.empty()) {
    index.offsets = {0, 0};
    return index;
  }
  // Interval range of each tetrahedron: k in [floor(lo), ceil(hi) - 1].
  const size_t n = mesh.simplices.size();
  std::vector<std::pair<int64_t, int64_t>> span(n);
  int64_t first = INT64_MAX, last = INT64_MIN;
  for (size_t i = 0; i < n; ++i) {
    float lo = mesh.positions[mesh.simplices[i][0]][3], hi = lo;
    for (int c = 1; c < 4; ++c) {
      const float w = mesh.positions[mesh.simplices[i][c]][3];
      lo = std::min(lo, w);
      hi = std::max(hi, w);
    }
    span[i] = {static_cast<int64_t>(std::floor(lo)), static_cast<int64_t>(std::ceil(hi)) - 1};
    first = std::min(first, span[i].first);
    last = std::max(last, span[i].second);
  }
  if (last < first) last = first;
  index.first = first;
  index.offsets.assign(static_cast<size_t>(last - first + 2), 0);
  for (const auto& [lo, hi] : span) {
    for (int64_t k = lo; k <= hi; ++k) ++index.offsets[static_cast<size_t>(k - first + 1)];
  }
  for (size_t k = 1; k < index.offsets.size(); ++k) index.offsets[k] += index.offsets[k - 1];
  index.tets.resize(index.offsets.back());
  std::vector<uint64_t> fill(index.offsets.begin(), index.offsets.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    for (int64_t k = span[i].first; k <= span[i].second; ++k) {
      index.tets[fill[static_cast<size_t>(k - first)]++] = static_cast<uint32_t>(i);
    }
  }
  return index;
}

namespace {

Side SideOf(const Mesh<4>& mesh, double time) {
  const TimeRange range = TimeRangeOf(mesh);
  return {(time - mesh.origin[3]) / mesh.spacing[3], range.first <= range.last && time == range.first};
}

}  // namespace

SliceCandidates CandidatesForSlice(const Mesh<4>& mesh, double time, const SliceIndex* index) {
  if (index == nullptr) return {nullptr, mesh.simplices.size()};
  const Side side = SideOf(mesh, time);
  const int64_t intervals = static_cast<int64_t>(index->offsets.size()) - 1;
  int64_t k = static_cast<int64_t>(side.inclusive ? std::floor(side.t) : std::ceil(side.t) - 1) - index->first;
  k = std::clamp<int64_t>(k, 0, intervals - 1);
  return {index->tets.data() + index->offsets[static_cast<size_t>(k)],
          index->offsets[static_cast<size_t>(k) + 1] - index->offsets[static_cast<size_t>(k)]};
}

absl::StatusOr<Mesh<3>> SliceAtTime(const Mesh<4>& mesh, double time, const SliceIndex* index, const Monitor* monitor) {
  const TimeRange range = TimeRangeOf(mesh);
  if (!std::isfinite(time) || (range.first <= range.last && (time < range.first || time > range.last))) {
    return absl::InvalidArgumentError(
        absl::StrCat("time ", time, " is outside the volume's time range [", range.first, ", ", range.last, "]"));
  }
  const Side side = SideOf(mesh, time);
  const SliceCandidates candidates = CandidatesForSlice(mesh, time, index);
  const size_t count = candidates.count;

  // 1. Cut every tetrahedron that straddles the hyperplane, in fixed-size
  // blocks so that the order (and the mesh) does not depend on the threads.
  constexpr size_t kBlock = 1 << 14;
  const size_t blocks = (count + kBlock - 1) / kBlock;
  std::vector<std::vector<Cut>> cuts(blocks);
  tbb::parallel_for(size_t{0}, blocks, [&](size_t block) {
    if (IsCancelled(monitor)) return;
    const size_t end = std::min(count, (block + 1) * kBlock);
    for (size_t c = block * kBlock; c < end; ++c) {
      const Simplex<4>& tet = mesh.simplices[candidates[c]];
      unsigned below = 0;
      std::array<bool, 4> at_t{};
      for (int i = 0; i < 4; ++i) {
        const float w = mesh.positions[tet[i]][3];
        below |= static_cast<unsigned>(side.Below(w)) << i;
        at_t[static_cast<size_t>(i)] = w == side.t;
      }
      if (below != 0 && below != 15) cuts[block].push_back(CutOf(tet, below, at_t));
    }
  });
  if (IsCancelled(monitor)) return absl::CancelledError("slicing cancelled");

  // 2. Weld, collapsing the cut points at vertices exactly at w = t into
  // those vertices; 3. undo the collapses that broke the manifold, until
  // none does (at worst none is left: the slice at t - epsilon).
  absl::flat_hash_map<uint32_t, uint32_t> at_t;  // vertices at w = t -> their number
  for (auto& block : cuts) {
    for (Cut& cut : block) {
      for (int i = 0; i < cut.size; ++i) {
        Corner& c = cut.corners[i];
        if (c.at >= 0) c.at_index = at_t.try_emplace(c.AtVertex(), static_cast<uint32_t>(at_t.size())).first->second;
      }
    }
  }
  std::vector<char> collapsed(at_t.size(), 1);
  for (;;) {
    if (IsCancelled(monitor)) return absl::CancelledError("slicing cancelled");
    std::vector<uint64_t> keys;
    Mesh<3> out = Weld(mesh, side, cuts, collapsed, keys);
    if (at_t.empty()) return out;
    const std::vector<uint32_t> broken = BrokenCollapses(out, keys);
    if (broken.empty()) return out;
    for (uint32_t v : broken) collapsed[at_t.at(v)] = 0;
  }
}

}  // namespace ariso
