#include "ariso/extract/extract_elements.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <vector>

#include <tbb/parallel_for.h>

#include "absl/strings/str_cat.h"
#include "ariso/base/concatenate.h"
#include "ariso/base/cube.h"
#include "ariso/base/grid_index.h"
#include "ariso/base/iso_table.h"
#include "ariso/extract/edge_vertex.h"

namespace ariso {
namespace {

// Removes pairs of simplices with the same vertices and opposite orientation
// (`vertices`: the mesh's vertex count). Simplices with the same vertices
// share their least one, so they are found within the buckets of a counting
// sort by least vertex; in each group, the simplices of either orientation
// are paired in index order.
template <int D>
void CancelFolds(std::vector<Simplex<D>>& simplices, size_t vertices) {
  const auto least = [&](size_t i) { return *std::min_element(simplices[i].begin(), simplices[i].end()); };
  std::vector<uint32_t> start(vertices + 1, 0);
  for (size_t i = 0; i < simplices.size(); ++i) ++start[least(i) + 1];
  bool shared = false;
  for (size_t v = 0; v < vertices; ++v) {
    shared |= start[v + 1] > 1;
    start[v + 1] += start[v];
  }
  if (!shared) return;
  std::vector<uint32_t> bucketed(simplices.size());
  {
    std::vector<uint32_t> at(start.begin(), start.end() - 1);
    for (size_t i = 0; i < simplices.size(); ++i) bucketed[at[least(i)]++] = static_cast<uint32_t>(i);
  }
  struct Entry {
    Simplex<D> sorted;
    uint32_t index;
    bool odd;  // orientation relative to the sorted order
    bool operator<(const Entry& o) const {
      for (int k = 0; k < D; ++k) {
        if (sorted[k] != o.sorted[k]) return sorted[k] < o.sorted[k];
      }
      return index < o.index;
    }
  };
  std::vector<uint8_t> drop(simplices.size(), 0);
  std::atomic<bool> any = false;
  const auto sorted = [&](uint32_t i) {
    Entry e{simplices[i], i, false};
    for (int a = 1; a < D; ++a) {  // insertion sort, counting swaps
      for (int b = a; b > 0 && e.sorted[b - 1] > e.sorted[b]; --b) {
        std::swap(e.sorted[b - 1], e.sorted[b]);
        e.odd = !e.odd;
      }
    }
    return e;
  };
  const auto same = [](const Simplex<D>& x, const Simplex<D>& y) {
    for (int k = 0; k < D; ++k) {
      if (x[k] != y[k]) return false;
    }
    return true;
  };
  tbb::parallel_for(size_t{0}, vertices, [&](size_t v) {
    const uint32_t first = start[v], size = start[v + 1] - start[v];
    if (size < 2) return;
    // Most buckets hold no two alike: look before allocating.
    constexpr uint32_t kFew = 16;
    if (size <= kFew) {
      std::array<Simplex<D>, kFew> few;
      bool alike = false;
      for (uint32_t k = 0; k < size && !alike; ++k) {
        few[k] = sorted(bucketed[first + k]).sorted;
        for (uint32_t j = 0; j < k && !alike; ++j) alike = same(few[j], few[k]);
      }
      if (!alike) return;
    }
    std::vector<Entry> entries;
    for (uint32_t k = first; k < first + size; ++k) entries.push_back(sorted(bucketed[k]));
    std::sort(entries.begin(), entries.end());
    std::vector<uint32_t> even, odd;
    for (size_t i = 0; i < entries.size();) {
      size_t j = i;
      even.clear();
      odd.clear();
      for (; j < entries.size() && same(entries[j].sorted, entries[i].sorted); ++j) {
        (entries[j].odd ? odd : even).push_back(entries[j].index);
      }
      for (size_t k = 0; k < std::min(even.size(), odd.size()); ++k) {
        drop[even[k]] = drop[odd[k]] = 1;
        any.store(true, std::memory_order_relaxed);
      }
      i = j;
    }
  });
  if (!any) return;
  size_t out = 0;
  for (size_t i = 0; i < simplices.size(); ++i) {
    if (!drop[i]) simplices[out++] = simplices[i];
  }
  simplices.resize(out);
}

}  // namespace

template <int D>
absl::StatusOr<Mesh<D>> ExtractElements(const Grid<D>& grid, const ValueOverlay& overlay, const Elements<D>& elements,
                                        const ElementEdges<D>& edges, double isovalue,
                                        const ElementExtractOptions<D>& options, const Monitor* monitor) {
  constexpr int kEdges = kCubeEdges<D>;
  if (!std::isfinite(isovalue)) return absl::InvalidArgumentError("the isovalue must be a finite number");
  if (elements.dims != grid.dims) return absl::InvalidArgumentError("the elements do not belong to this grid");
  if (!edges.band.Contains(isovalue)) {
    return absl::InvalidArgumentError(absl::StrCat("the isovalue ", isovalue, " lies outside the band [", edges.band.lo,
                                                   ", ", edges.band.hi, "] of the edge index"));
  }
  if (edges.cuttable.size() != edges.active.size() || edges.first.size() != edges.active.size() ||
      (!edges.active.empty() && edges.active.back() >= elements.corners.size())) {
    return absl::InvalidArgumentError("the edge index does not belong to these elements");
  }
  if (const Grid<D>* g = options.gradient_grid) {
    bool holds = g->type() == grid.type() && overlay.size() == 0;
    for (int a = 0; a < D; ++a) {
      holds &= options.gradient_offset[a] >= 0 && options.gradient_offset[a] + grid.dims[a] <= g->dims[a];
    }
    if (!holds) {
      return absl::InvalidArgumentError(
          "the gradient grid must hold the grid, have its sample type, and come without a cleanup overlay");
    }
  }
  Mesh<D> mesh;
  mesh.grid_dims = grid.dims;
  mesh.spacing = grid.spacing;
  mesh.origin = grid.origin;
  const auto strides = grid.strides();
  const size_t n = edges.active.size();
  constexpr size_t kChunk = 4096;
  const size_t chunks = (n + kChunk - 1) / kChunk;
  StageProgress progress(monitor, "extract", static_cast<int64_t>(chunks + 2));

  const auto extract = [&](const auto& samples) {
    auto value = [&](int64_t i) { return overlay.Value(samples, i); };
    auto plus = [&](int64_t i) { return value(i) > isovalue; };

    // 1. Patch simplices of every active element, as edge numbers.
    std::vector<std::vector<Simplex<D>>> parts(chunks);
    tbb::parallel_for(size_t{0}, chunks, [&](size_t chunk) {
      if (progress.Cancelled()) return;
      auto& out = parts[chunk];
      for (size_t k = chunk * kChunk; k < std::min(n, (chunk + 1) * kChunk); ++k) {
        const ElementCorners<D>& e = elements.corners[edges.active[k]];
        uint32_t labels = 0;
        for (int c = 0; c < (1 << D); ++c) labels |= static_cast<uint32_t>(plus(e[static_cast<size_t>(c)])) << c;
        const IsoPatch<D> patch = LookupPatch<D>(labels);
        for (uint32_t s = 0; s < patch.size; ++s) {
          Simplex<D> simplex{};
          bool degenerate = false;
          for (int j = 0; j < D; ++j) {
            simplex[static_cast<size_t>(j)] = edges.Number(k, patch.simplex(s)[j]);
            for (int i = 0; i < j; ++i)
              degenerate |= simplex[static_cast<size_t>(i)] == simplex[static_cast<size_t>(j)];
          }
          if (!degenerate) out.push_back(simplex);
        }
      }
      progress.Add(1);
    });
    if (progress.Cancelled()) return;
    mesh.simplices = Concatenate(parts);

    // 2. One vertex per edge in use, in edge order.
    std::vector<uint32_t> vertex(edges.edges(), 0);
    tbb::parallel_for(size_t{0}, mesh.simplices.size(), [&](size_t i) {
      for (const uint32_t e : mesh.simplices[i])
        std::atomic_ref<uint32_t>(vertex[e]).store(1, std::memory_order_relaxed);
    });
    std::vector<uint32_t> edge_of;  // vertex -> edge
    for (size_t e = 0; e < vertex.size(); ++e) {
      if (vertex[e] != 0) {
        vertex[e] = static_cast<uint32_t>(edge_of.size());
        edge_of.push_back(static_cast<uint32_t>(e));
      }
    }
    tbb::parallel_for(size_t{0}, mesh.simplices.size(), [&](size_t i) {
      for (uint32_t& e : mesh.simplices[i]) e = vertex[e];
    });
    std::vector<uint32_t>().swap(vertex);
    progress.Add(1);

    // 3. A simplex made twice with opposite orientations (by two degenerate
    // elements folding onto each other) is a zero-volume fold: drop both.
    CancelFolds<D>(mesh.simplices, edge_of.size());
    if (progress.Cancelled()) return;

    // 4. Positions (and normals) from the edge alone. The normals' gradients
    // read the grid, or the gradient grid around it (without an overlay then).
    const Grid<D>& field = options.gradient_grid != nullptr ? *options.gradient_grid : grid;
    const auto& field_samples = std::get<std::decay_t<decltype(samples)>>(field.samples);
    const auto field_value = [&](int64_t i) { return overlay.Value(field_samples, i); };
    const auto field_strides = field.strides();
    mesh.positions.resize(edge_of.size());
    if (options.normals) mesh.normals.resize(edge_of.size());
    if (options.vertex_edges) options.vertex_edges->resize(edge_of.size());
    tbb::parallel_for(size_t{0}, edge_of.size(), [&](size_t v) {
      const uint32_t slot = edges.slots[edge_of[v]];
      const ElementCorners<D>& element = elements.corners[edges.active[slot / kEdges]];
      const CubeEdge& edge = CubeEdges<D>()[slot % kEdges];
      const int64_t u = std::min(element[edge.lo], element[edge.hi]);
      const int64_t w = std::max(element[edge.lo], element[edge.hi]);
      if (options.vertex_edges) (*options.vertex_edges)[v] = {u, w};
      auto pu = CoordsOf<int64_t>(grid.dims, u);
      const auto pw = CoordsOf<int64_t>(grid.dims, w);
      int axis = -1, differing = 0;
      for (int a = 0; a < D; ++a) {
        if (pu[a] != pw[a]) {
          axis = a;
          ++differing;
        }
      }
      int64_t i0 = u, i1 = w;
      std::array<int64_t, D> p0 = pu, p1 = pw;
      if (differing == 1 && pw[axis] - pu[axis] > 1) {
        // The first sign change on the grid line from u towards w.
        const bool first = plus(u);
        int64_t step = 0;
        while (step + 1 < pw[axis] - pu[axis] && plus(u + (step + 1) * strides[axis]) == first) ++step;
        i0 = u + step * strides[axis];
        i1 = i0 + strides[axis];
        p0[axis] = pu[axis] + step;
        p1 = p0;
        ++p1[axis];
      }
      const double t = EdgeInterpolant(value(i0), value(i1), isovalue);
      Point<D>& pos = mesh.positions[v];
      for (int a = 0; a < D; ++a) {
        pos[a] = static_cast<float>(static_cast<double>(p0[a]) + t * static_cast<double>(p1[a] - p0[a]));
      }
      if (options.normals) {
        std::array<int64_t, D> q0 = p0, q1 = p1;  // the same points in the field
        for (int a = 0; a < D; ++a) {
          q0[a] += options.gradient_offset[a];
          q1[a] += options.gradient_offset[a];
        }
        mesh.normals[v] = BlendNormal<D>(Gradient<D>(field_value, field.dims, field_strides, q0, field.Index(q0)),
                                         Gradient<D>(field_value, field.dims, field_strides, q1, field.Index(q1)), t);
      }
    });
    progress.Add(1);
  };
  grid.Visit(extract);
  if (progress.Cancelled()) return absl::CancelledError("extraction cancelled");
  return mesh;
}

template absl::StatusOr<Mesh<3>> ExtractElements<3>(const Grid<3>&, const ValueOverlay&, const Elements<3>&,
                                                    const ElementEdges<3>&, double, const ElementExtractOptions<3>&,
                                                    const Monitor*);
template absl::StatusOr<Mesh<4>> ExtractElements<4>(const Grid<4>&, const ValueOverlay&, const Elements<4>&,
                                                    const ElementEdges<4>&, double, const ElementExtractOptions<4>&,
                                                    const Monitor*);

}  // namespace ariso
