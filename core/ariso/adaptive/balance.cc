#include "ariso/adaptive/balance.h"

#include <algorithm>
#include <limits>
#include <numeric>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

namespace ariso {
namespace {

// The axis along which P must be halved because of its neighbour Q, or -1.
template <int D>
int AxisToSplit(const Box<D>& p, const Box<D>& q) {
  std::array<bool, D> touch{};
  int p_larger = -1;
  bool q_larger = false;
  for (int a = 0; a < D; ++a) {
    touch[a] = p.hi[a] == q.lo[a] || q.hi[a] == p.lo[a];
    if (touch[a]) continue;
    if (p.size(a) > q.size(a) && p_larger < 0) p_larger = a;
    q_larger |= q.size(a) > p.size(a);
  }
  // Partial overlap: the contact is a face of neither box.
  if (p_larger >= 0 && q_larger) return p_larger;
  // An edge of P along a properly containing an edge of Q more than twice shorter.
  for (int a = 0; a < D; ++a) {
    if (touch[a] || p.size(a) <= 2 * q.size(a)) continue;
    bool on_edge_line = true;
    for (int b = 0; b < D && on_edge_line; ++b) {
      if (b == a) continue;
      on_edge_line = p.lo[b] == q.lo[b] || p.lo[b] == q.hi[b] || p.hi[b] == q.lo[b] || p.hi[b] == q.hi[b];
    }
    if (on_edge_line) return a;
  }
  return -1;
}

}  // namespace

template <int D>
absl::Status Rebalance(BoxSet<D>& set, const Monitor* monitor, const std::vector<int32_t>* seeds,
                       std::vector<int32_t>* changed) {
  auto& boxes = set.boxes;
  auto& alive = set.alive;
  const size_t first_new = boxes.size();
  std::vector<int32_t> wave;
  if (seeds == nullptr) {
    wave.resize(boxes.size());
    std::iota(wave.begin(), wave.end(), 0);
  } else {
    wave = *seeds;
    std::sort(wave.begin(), wave.end());
    wave.erase(std::unique(wave.begin(), wave.end()), wave.end());
  }
  std::vector<uint8_t> in_wave(boxes.size(), 0);
  std::vector<int8_t> axis;
  std::vector<int32_t> asker;  // per wave box with an axis: the neighbour that asked
  std::vector<int32_t> halves;
  tbb::enumerable_thread_specific<std::vector<int32_t>> pushed, around;
  // The axis `box` (id) must be halved along because of its neighbour of
  // lowest id that asks for one (`first`), or -1; `neighbours` receives
  // them (some more than once).
  const auto first_axis = [&](const Box<D>& box, int32_t id, std::vector<int32_t>& neighbours, int32_t& first) {
    neighbours.clear();
    first = std::numeric_limits<int32_t>::max();
    int along = -1;
    set.index.ForEachNeighbour(box, id, [&](int32_t n) {
      neighbours.push_back(n);
      if (n > first) return;
      if (const int a = AxisToSplit(box, boxes[static_cast<size_t>(n)]); a >= 0) {
        first = n;
        along = a;
      }
    });
    return along;
  };
  while (!wave.empty()) {
    if (IsCancelled(monitor)) return absl::CancelledError("balancing cancelled");
    std::erase_if(wave, [&](int32_t id) { return !alive[static_cast<size_t>(id)]; });
    const bool everyone = wave.size() == boxes.size();
    for (int32_t id : wave) in_wave[static_cast<size_t>(id)] = 1;
    // Read only, in parallel: the axis each box of the wave must be halved
    // along, and (for one that stays) the neighbours outside the wave that
    // must split because of it (those inside see it themselves).
    axis.assign(wave.size(), -1);
    asker.resize(wave.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, wave.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
      if (IsCancelled(monitor)) return;
      std::vector<int32_t>& neighbours = around.local();
      std::vector<int32_t>& out = pushed.local();
      for (size_t k = r.begin(); k < r.end(); ++k) {
        const int32_t id = wave[k];
        const Box<D>& box = boxes[static_cast<size_t>(id)];
        // A unit cube never splits; when every box is in the wave, it has
        // nothing to push either.
        if (everyone && box.is_unit()) continue;
        axis[k] = static_cast<int8_t>(first_axis(box, id, neighbours, asker[k]));
        if (axis[k] >= 0 || everyone) continue;  // its halves check both ways in the next wave
        for (int32_t n : neighbours) {
          if (!in_wave[static_cast<size_t>(n)] && AxisToSplit(boxes[static_cast<size_t>(n)], box) >= 0)
            out.push_back(n);
        }
      }
    });
    // Then the halvings, in wave order, each checked again against the
    // neighbours as the halvings before it left them where the neighbour
    // that asked was halved (that can lift the reason, or let another ask
    // first; while it stands, it is still the first: halves have higher ids
    // than every box before them); the next wave is their halves, the
    // neighbours pushed and the boxes whose reason was lifted (they look
    // both ways then).
    if (IsCancelled(monitor)) return absl::CancelledError("balancing cancelled");
    std::vector<int32_t> next;
    std::vector<int32_t>& neighbours = around.local();
    for (size_t k = 0; k < wave.size(); ++k) {
      if ((k & 0xFFF) == 0 && IsCancelled(monitor)) return absl::CancelledError("balancing cancelled");
      in_wave[static_cast<size_t>(wave[k])] = 0;
      if (axis[k] < 0) continue;
      const int a = alive[static_cast<size_t>(asker[k])]
                        ? axis[k]
                        : first_axis(boxes[static_cast<size_t>(wave[k])], wave[k], neighbours, asker[k]);
      if (a < 0) {  // it stays, but did not queue the neighbours it may split: next wave
        next.push_back(wave[k]);
        continue;
      }
      halves.clear();
      set.Halve(wave[k], 1u << a, halves);
      next.insert(next.end(), halves.begin(), halves.end());
    }
    for (std::vector<int32_t>& out : pushed) {
      next.insert(next.end(), out.begin(), out.end());
      out.clear();
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    in_wave.resize(boxes.size(), 0);
    wave = std::move(next);
  }
  if (changed != nullptr) {
    changed->clear();
    if (seeds != nullptr) {
      for (int32_t id : *seeds) {
        if (alive[static_cast<size_t>(id)]) changed->push_back(id);
      }
    }
    for (size_t i = first_new; i < boxes.size(); ++i) {
      if (alive[i]) changed->push_back(static_cast<int32_t>(i));
    }
  }
  return absl::OkStatus();
}

template <int D>
absl::StatusOr<Partition<D>> Balance(const Partition<D>& partition, const Monitor* monitor) {
  BoxSet<D> set(partition);
  if (absl::Status s = Rebalance(set, monitor); !s.ok()) return s;
  Partition<D> out;
  out.dims = partition.dims;
  for (int32_t id : set.AliveIds()) out.boxes.push_back(set.boxes[static_cast<size_t>(id)]);
  return out;
}

template absl::Status Rebalance<3>(BoxSet<3>&, const Monitor*, const std::vector<int32_t>*, std::vector<int32_t>*);
template absl::Status Rebalance<4>(BoxSet<4>&, const Monitor*, const std::vector<int32_t>*, std::vector<int32_t>*);
template absl::StatusOr<Partition<3>> Balance<3>(const Partition<3>&, const Monitor*);
template absl::StatusOr<Partition<4>> Balance<4>(const Partition<4>&, const Monitor*);

}  // namespace ariso
