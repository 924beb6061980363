#include "ariso/isosurface.h"

#include <chrono>
#include <cmath>

#include "ariso/extract_full.h"
#include "ariso/sign_labels.h"
#include "ariso/status_macros.h"

namespace ariso {
namespace {

class Stopwatch {
 public:
  double Lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

template <int D>
absl::StatusOr<Isosurface<D>> ExtractIsosurface(const Grid<D>& grid, const IsosurfaceRequest& request,
                                                const Monitor* monitor) {
  if (!std::isfinite(request.isovalue)) return absl::InvalidArgumentError("the isovalue must be a finite number");
  Isosurface<D> result;
  Stopwatch watch;
  const SignLabels<D> labels = ComputeSignLabels(grid, request.isovalue, monitor);
  if (monitor != nullptr && monitor->Cancelled()) return absl::CancelledError("extraction cancelled");
  ARISO_ASSIGN_OR_RETURN(result.mesh,
                         ExtractFull(grid, labels, request.isovalue, {.normals = request.normals}, monitor));
  result.seconds.emplace_back("extract", watch.Lap());
  return result;
}

template absl::StatusOr<Isosurface<3>> ExtractIsosurface<3>(const Grid<3>&, const IsosurfaceRequest&,
                                                            const Monitor*);
template absl::StatusOr<Isosurface<4>> ExtractIsosurface<4>(const Grid<4>&, const IsosurfaceRequest&,
                                                            const Monitor*);

}  // namespace ariso
