#include "ariso/balance.h"

#include <deque>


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
  std::vector<uint8_t> queued(boxes.size(), 0);
  std::deque<int32_t> queue;
  std::vector<int32_t> neighbours, halves;
  auto push = [&](int32_t id) {
    if (alive[static_cast<size_t>(id)] && !queued[static_cast<size_t>(id)]) {
      queued[static_cast<size_t>(id)] = 1;
      queue.push_back(id);
    }
  };
  if (seeds == nullptr) {
    for (size_t i = 0; i < boxes.size(); ++i) push(static_cast<int32_t>(i));
  } else {
    for (int32_t id : *seeds) push(id);
  }
  int64_t steps = 0;
  while (!queue.empty()) {
    if ((++steps & 0xFFF) == 0 && IsCancelled(monitor)) {
      return absl::CancelledError("balancing cancelled");
    }
    const int32_t id = queue.front();
    queue.pop_front();
    queued[static_cast<size_t>(id)] = 0;
    if (!alive[static_cast<size_t>(id)]) continue;
    const Box<D> box = boxes[static_cast<size_t>(id)];
    set.index.Neighbours(box, id, neighbours);
    // Both ways: a neighbour that must split because of this box is queued
    // (so only changed boxes need queueing, not their neighbours).
    int axis = -1;
    for (int32_t n : neighbours) {
      const Box<D>& q = boxes[static_cast<size_t>(n)];
      if (axis < 0) axis = AxisToSplit(box, q);
      if (!queued[static_cast<size_t>(n)] && AxisToSplit(q, box) >= 0) push(n);
    }
    if (axis < 0) continue;
    halves.clear();
    set.Halve(id, 1u << axis, halves);
    queued.resize(boxes.size(), 0);
    for (int32_t h : halves) push(h);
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
