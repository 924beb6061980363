#include "ariso/adaptive/partition.h"

#include <algorithm>
#include <bit>
#include <cmath>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ariso/adaptive/box_error.h"
#include "ariso/adaptive/monotonicity.h"
#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

// The ways to cut a 2^i-block into equal dyadic parts: j[a] halvings along
// axis a, in the order they are tried.
template <int D>
std::vector<std::array<int, D>> Candidates(int i, int ratio) {
  std::vector<std::array<int, D>> out;
  std::array<int, D> end;
  end.fill(i + 1);
  ForEachIn(std::array<int, D>{}, end, [&](const std::array<int, D>& j) {
    const auto [mn, mx] = std::minmax_element(j.begin(), j.end());
    if ((int64_t{1} << (*mx - *mn)) <= ratio) out.push_back(j);
  });
  auto key = [](const std::array<int, D>& c) {
    int sum = 0;
    for (int x : c) sum += x;
    const auto [mn, mx] = std::minmax_element(c.begin(), c.end());
    return std::make_pair(sum, *mx - *mn);
  };
  std::stable_sort(out.begin(), out.end(), [&](const auto& x, const auto& y) { return key(x) < key(y); });
  return out;
}

template <int D>
class BlockPartitioner {
 public:
  BlockPartitioner(const Grid<D>& grid, const BandFlags<D>& flags, const PartitionOptions<D>& options)
      : flags_(flags),
        options_(options),
        levels_(std::countr_zero(static_cast<unsigned>(options.max_box))),
        error_(grid, flags.overlay, flags.band) {
    for (int i = 0; i <= levels_; ++i) candidates_.push_back(Candidates<D>(i, options.ratio));
  }

  void Run(const Coord<D>& origin, std::vector<Box<D>>& out) {
    mono_.Load(flags_, origin, options_.max_box);
    origin_ = origin;
    Solve(levels_, origin, out);
  }

 private:
  bool Inside(const Coord<D>& lo, int side) const {
    for (int a = 0; a < D; ++a) {
      if (lo[a] + side > origin_[a] + mono_.extent()[a]) return false;
    }
    return true;
  }
  bool Inside(const Box<D>& box) const {
    for (int a = 0; a < D; ++a) {
      if (box.hi[a] > origin_[a] + mono_.extent()[a]) return false;
    }
    return true;
  }
  bool Starts(const Coord<D>& lo) const {
    for (int a = 0; a < D; ++a) {
      if (lo[a] >= origin_[a] + mono_.extent()[a]) return false;
    }
    return true;
  }
  bool Accepts(const Box<D>& part) {
    if (part.is_unit()) return true;
    if (options_.roi && part.Overlaps(*options_.roi)) return false;
    // On a unit face, the part's face must be one cube's (it may reach deeper).
    for (int a = 0; a < D; ++a) {
      if ((options_.unit_faces[a][0] && part.lo[a] == 0) ||
          (options_.unit_faces[a][1] && part.hi[a] == flags_.lo.dims[a] - 1)) {
        for (int b = 0; b < D; ++b) {
          if (b != a && part.hi[b] - part.lo[b] > 1) return false;
        }
      }
    }
    if (!mono_.HasMP(part)) return false;
    return options_.max_error <= 0 || error_.Estimate(part) <= options_.max_error;
  }

  void Solve(int i, const Coord<D>& lo, std::vector<Box<D>>& out) {
    const int side = 1 << i;
    if (i == 0) {
      Box<D> cube{lo, lo};
      for (int a = 0; a < D; ++a) ++cube.hi[a];
      out.push_back(cube);
      return;
    }
    // A whole block tries itself first among its candidates, whatever its
    // children reach (they are at least 2^D boxes): when it succeeds, they
    // need not be solved.
    const bool whole = Inside(lo, side);
    if (whole) {
      Box<D> block{lo, lo};
      for (int a = 0; a < D; ++a) block.hi[a] += side;
      if (Accepts(block)) {
        out.push_back(block);
        return;
      }
    }
    const size_t start = out.size();
    const int half = side / 2;
    for (int c = 0; c < (1 << D); ++c) {
      Coord<D> child = lo;
      for (int a = 0; a < D; ++a) child[a] += (c >> a & 1) * half;
      if (Starts(child)) Solve(i - 1, child, out);
    }
    // A block cut by the grid's end takes a candidate only if each of its
    // parts lies wholly inside the grid or wholly beyond it (the latter are
    // left out): a grid one cube thick along an axis still merges.
    const size_t children = out.size() - start;
    for (const auto& j : candidates_[static_cast<size_t>(i)]) {
      int k = 0;
      for (int x : j) k += x;
      if (whole && k == 0) continue;  // tried above
      if (whole && (size_t{1} << k) >= children) break;
      // Parts of sides side >> j[a], in x-fastest order.
      parts_.clear();
      std::array<int, D> count{}, p{};
      for (int a = 0; a < D; ++a) count[a] = 1 << j[a];
      bool ok = true;
      for (int n = 0; n < (1 << k) && ok; ++n) {
        int rest = n;
        Box<D> part;
        for (int a = 0; a < D; ++a) {
          p[a] = rest % count[a];
          rest /= count[a];
          const int s = side >> j[a];
          part.lo[a] = lo[a] + p[a] * s;
          part.hi[a] = part.lo[a] + s;
        }
        if (!Starts(part.lo)) continue;
        ok = Inside(part) && Accepts(part);
        parts_.push_back(part);
      }
      if (!ok || parts_.size() >= children) continue;
      out.resize(start);
      out.insert(out.end(), parts_.begin(), parts_.end());
      return;
    }
  }

  const BandFlags<D>& flags_;
  const PartitionOptions<D>& options_;
  int levels_;
  std::vector<std::vector<std::array<int, D>>> candidates_;
  BlockMonotonicity<D> mono_;
  BoxError<D> error_;
  Coord<D> origin_{};
  std::vector<Box<D>> parts_;
};

}  // namespace

template <int D>
absl::Status CheckPartitionOptions(const std::array<int64_t, D>& dims, const PartitionOptions<D>& options) {
  if (options.max_box < 1 || options.max_box > kMaxBlock ||
      !std::has_single_bit(static_cast<unsigned>(options.max_box))) {
    return absl::InvalidArgumentError(
        absl::StrCat("max box ", options.max_box, " must be a power of two from 1 to ", kMaxBlock));
  }
  if (options.ratio < 1) return absl::InvalidArgumentError(absl::StrCat("ratio ", options.ratio, " must be >= 1"));
  if (!std::isfinite(options.max_error) || options.max_error < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("max error ", options.max_error, " must be a finite number of voxels >= 0 (0: no bound)"));
  }
  if (options.roi) {
    const Box<D>& r = *options.roi;
    for (int a = 0; a < D; ++a) {
      if (r.lo[a] < 0 || r.hi[a] > dims[a] - 1 || r.lo[a] >= r.hi[a]) {
        return absl::InvalidArgumentError(
            absl::StrCat("the region of interest ", absl::StrJoin(r.lo, ","), ":", absl::StrJoin(r.hi, ","),
                         " must span at least one cube on every axis inside the grid's vertices 0..",
                         absl::StrJoin(dims, "x", [](std::string* s, int64_t d) { absl::StrAppend(s, d - 1); })));
      }
    }
  }
  return absl::OkStatus();
}

template <int D>
absl::StatusOr<Partition<D>> ComputePartition(const Grid<D>& grid, const BandFlags<D>& flags,
                                              const PartitionOptions<D>& options, const Monitor* monitor) {
  const auto& dims = flags.lo.dims;
  ARISO_RETURN_IF_ERROR(CheckPartitionOptions<D>(dims, options));
  Partition<D> partition;
  partition.dims = dims;
  std::array<int64_t, D> blocks{};
  int64_t num_blocks = 1;
  for (int a = 0; a < D; ++a) {
    blocks[a] = (dims[a] - 1 + options.max_box - 1) / options.max_box;
    num_blocks *= blocks[a];
  }
  if (num_blocks == 0) return partition;

  constexpr int64_t kChunk = 64;
  const int64_t chunks = (num_blocks + kChunk - 1) / kChunk;
  std::vector<std::vector<Box<D>>> results(static_cast<size_t>(chunks));
  // Made by a function: given the arguments, the container would keep its
  // own copies of them, the volume's samples and the flags among them.
  tbb::enumerable_thread_specific<BlockPartitioner<D>> partitioners(
      [&] { return BlockPartitioner<D>(grid, flags, options); });
  StageProgress progress(monitor, "partition", chunks);
  tbb::parallel_for(int64_t{0}, chunks, [&](int64_t chunk) {
    if (progress.Cancelled()) return;
    BlockPartitioner<D>& partitioner = partitioners.local();
    auto& out = results[static_cast<size_t>(chunk)];
    for (int64_t b = chunk * kChunk; b < std::min(num_blocks, (chunk + 1) * kChunk); ++b) {
      Coord<D> origin{};
      int64_t rest = b;
      for (int a = 0; a < D; ++a) {
        origin[a] = static_cast<int32_t>(rest % blocks[a] * options.max_box);
        rest /= blocks[a];
      }
      partitioner.Run(origin, out);
    }
    progress.Add(1);
  });
  if (progress.Cancelled()) return absl::CancelledError("partition cancelled");
  size_t total = 0;
  for (const auto& r : results) total += r.size();
  partition.boxes.reserve(total);
  for (auto& r : results) partition.boxes.insert(partition.boxes.end(), r.begin(), r.end());
  return partition;
}

template absl::Status CheckPartitionOptions<3>(const std::array<int64_t, 3>&, const PartitionOptions<3>&);
template absl::Status CheckPartitionOptions<4>(const std::array<int64_t, 4>&, const PartitionOptions<4>&);
template absl::StatusOr<Partition<3>> ComputePartition<3>(const Grid<3>&, const BandFlags<3>&,
                                                          const PartitionOptions<3>&, const Monitor*);
template absl::StatusOr<Partition<4>> ComputePartition<4>(const Grid<4>&, const BandFlags<4>&,
                                                          const PartitionOptions<4>&, const Monitor*);

}  // namespace ariso
