#include "ariso/balance.h"

#include <deque>

#include "ariso/box_index.h"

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
absl::StatusOr<Partition<D>> Balance(const Partition<D>& partition, const Monitor* monitor,
                                     const std::vector<int32_t>* seeds, std::vector<int32_t>* changed) {
  std::vector<Box<D>> boxes = partition.boxes;
  std::vector<uint8_t> alive(boxes.size(), 1), queued(boxes.size(), seeds == nullptr), seed(boxes.size(), 0);
  BoxIndex<D> index(partition.dims);
  for (size_t i = 0; i < boxes.size(); ++i) index.Assign(boxes[i], static_cast<int32_t>(i));
  std::deque<int32_t> queue;
  std::vector<int32_t> neighbours;
  if (seeds == nullptr) {
    for (size_t i = 0; i < boxes.size(); ++i) queue.push_back(static_cast<int32_t>(i));
  } else {
    for (int32_t id : *seeds) {
      seed[static_cast<size_t>(id)] = 1;
      index.Neighbours(boxes[static_cast<size_t>(id)], id, neighbours);
      neighbours.push_back(id);
      for (int32_t n : neighbours) {
        if (!queued[static_cast<size_t>(n)]) {
          queued[static_cast<size_t>(n)] = 1;
          queue.push_back(n);
        }
      }
    }
  }
  int64_t steps = 0;
  auto push = [&](int32_t id) {
    if (alive[static_cast<size_t>(id)] && !queued[static_cast<size_t>(id)]) {
      queued[static_cast<size_t>(id)] = 1;
      queue.push_back(id);
    }
  };
  while (!queue.empty()) {
    if ((++steps & 0xFFFF) == 0 && monitor != nullptr && monitor->Cancelled()) {
      return absl::CancelledError("balancing cancelled");
    }
    const int32_t id = queue.front();
    queue.pop_front();
    queued[static_cast<size_t>(id)] = 0;
    if (!alive[static_cast<size_t>(id)]) continue;
    const Box<D> box = boxes[static_cast<size_t>(id)];
    index.Neighbours(box, id, neighbours);
    int axis = -1;
    for (int32_t n : neighbours) {
      axis = AxisToSplit(box, boxes[static_cast<size_t>(n)]);
      if (axis >= 0) break;
    }
    if (axis < 0) continue;
    alive[static_cast<size_t>(id)] = 0;
    for (const Box<D>& half : box.Halves(axis)) {
      const auto half_id = static_cast<int32_t>(boxes.size());
      boxes.push_back(half);
      alive.push_back(1);
      queued.push_back(0);
      index.Assign(half, half_id);
      push(half_id);
    }
    for (int32_t n : neighbours) push(n);
  }
  Partition<D> out;
  out.dims = partition.dims;
  if (changed != nullptr) changed->clear();
  for (size_t i = 0; i < boxes.size(); ++i) {
    if (!alive[i]) continue;
    if (changed != nullptr && (i >= seed.size() || seed[i])) changed->push_back(static_cast<int32_t>(out.boxes.size()));
    out.boxes.push_back(boxes[i]);
  }
  return out;
}

template absl::StatusOr<Partition<3>> Balance<3>(const Partition<3>&, const Monitor*, const std::vector<int32_t>*,
                                                 std::vector<int32_t>*);
template absl::StatusOr<Partition<4>> Balance<4>(const Partition<4>&, const Monitor*, const std::vector<int32_t>*,
                                                 std::vector<int32_t>*);

}  // namespace ariso
