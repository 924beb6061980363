#include "ariso/volumes/volume_source.h"

#include <bit>
#include <cstring>
#include <filesystem>
#include <limits>
#include <span>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ariso/base/status_macros.h"
#include "ariso/volumes/mapped_file.h"
#include "ariso/volumes/nifti.h"
#include "ariso/volumes/nrrd.h"
#include "ariso/volumes/volume_io.h"
#include "ariso/volumes/zarr.h"

namespace ariso {
namespace io_internal {

template <int D>
VolumeShape ShapeOf(const Grid<D>& grid) {
  VolumeShape shape;
  shape.dimension = D;
  shape.type = grid.type();
  for (int a = 0; a < D; ++a) {
    shape.dims[a] = grid.dims[a];
    shape.spacing[a] = grid.spacing[a];
    shape.origin[a] = grid.origin[a];
  }
  shape.index_to_world = grid.index_to_world;
  return shape;
}
template VolumeShape ShapeOf<3>(const Grid<3>&);
template VolumeShape ShapeOf<4>(const Grid<4>&);

absl::StatusOr<int64_t> CheckRegion(const std::string& name, const VolumeShape& shape, const std::array<int64_t, 4>& lo,
                                    const std::array<int64_t, 4>& hi, int64_t max_bytes) {
  const auto d = static_cast<size_t>(shape.dimension);
  const std::span<const int64_t> l(lo.data(), d), h(hi.data(), d), dims(shape.dims.data(), d);
  const auto region = [&] {
    return absl::StrCat("region [", absl::StrJoin(l, ","), "] .. [", absl::StrJoin(h, ","), ")");
  };
  std::vector<int64_t> sizes;
  for (size_t a = 0; a < d; ++a) {
    if (lo[a] < 0 || hi[a] > shape.dims[a]) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": ", region(), " reaches outside the volume of ",
                                                     absl::StrJoin(dims, "x"), " vertices (axis ", a, ")"));
    }
    if (hi[a] <= lo[a])
      return absl::InvalidArgumentError(absl::StrCat(name, ": ", region(), " is empty (axis ", a, ")"));
    sizes.push_back(hi[a] - lo[a]);
  }
  auto bytes = CheckedSampleBytes(sizes, shape.type, max_bytes);
  if (!bytes.ok()) return WithPath(name, bytes.status());
  return bytes;
}

absl::StatusOr<Volume> RegionVolume(const VolumeShape& shape, const std::array<int64_t, 4>& lo,
                                    const std::array<int64_t, 4>& hi, Samples samples) {
  auto build = [&]<int D>() -> absl::StatusOr<Volume> {
    std::array<int64_t, D> dims{};
    std::array<double, D> spacing{}, origin{};
    for (int a = 0; a < D; ++a) {
      dims[a] = hi[a] - lo[a];
      spacing[a] = shape.spacing[a];
      origin[a] = lo[a] == 0 ? shape.origin[a] : shape.origin[a] + static_cast<double>(lo[a]) * shape.spacing[a];
    }
    ARISO_ASSIGN_OR_RETURN(Grid<D> grid, MakeGrid<D>(dims, std::move(samples), spacing, origin));
    grid.index_to_world = shape.index_to_world;
    return Volume(std::move(grid));
  };
  if (shape.dimension == 3) return build.template operator()<3>();
  return build.template operator()<4>();
}

}  // namespace io_internal

namespace {

using io_internal::MappedFile;

Samples SamplesOfType(ScalarType type, int64_t count) {
  return io_internal::WithScalarType(
      type, [&](auto zero) { return Samples(std::vector<decltype(zero)>(static_cast<size_t>(count))); });
}

char* BytesOf(Samples& samples) {
  return std::visit([](auto& v) { return reinterpret_cast<char*>(v.data()); }, samples);
}

// Copies the box [lo, hi) of an x-fastest array of `shape.dims` at `src`
// into `dst` (x fastest over hi - lo), one row along x at a time. After each
// plane (fixed z and t) calls plane_done(begin, end), the bytes of `src` the
// plane was read from, and returns its status.
template <class PlaneDone>
absl::Status CopyBox(const char* src, const VolumeShape& shape, const std::array<int64_t, 4>& lo,
                     const std::array<int64_t, 4>& hi, char* dst, const Monitor* monitor, PlaneDone&& plane_done) {
  const auto size = static_cast<int64_t>(ScalarSize(shape.type));
  const std::array<int64_t, 4>& dims = shape.dims;
  std::array<int64_t, 4> l = lo, h = hi;
  for (int a = shape.dimension; a < 4; ++a) {
    l[a] = 0;
    h[a] = 1;
  }
  const int64_t row = (h[0] - l[0]) * size;
  io_internal::ReadProgress progress(monitor, (h[2] - l[2]) * (h[3] - l[3]));
  int64_t planes = 0;
  ARISO_RETURN_IF_ERROR(progress.Update(0));
  for (int64_t t = l[3]; t < h[3]; ++t) {
    for (int64_t z = l[2]; z < h[2]; ++z) {
      const int64_t plane = (t * dims[2] + z) * dims[1];
      const int64_t begin = ((plane + l[1]) * dims[0] + l[0]) * size;
      for (int64_t y = l[1]; y < h[1]; ++y) {
        std::memcpy(dst, src + ((plane + y) * dims[0] + l[0]) * size, static_cast<size_t>(row));
        dst += row;
      }
      plane_done(begin, ((plane + h[1] - 1) * dims[0] + l[0]) * size + row);
      ARISO_RETURN_IF_ERROR(progress.Update(++planes));
    }
  }
  return absl::OkStatus();
}

// A volume in memory.
class InMemory final : public VolumeSource {
 public:
  InMemory(Volume volume, int64_t max_bytes)
      : volume_(std::move(volume)),
        shape_(std::visit([](const auto& g) { return io_internal::ShapeOf(g); }, volume_)),
        max_bytes_(max_bytes) {}

  const VolumeShape& shape() const override { return shape_; }

  absl::StatusOr<Volume> ReadRegion(const std::array<int64_t, 4>& lo, const std::array<int64_t, 4>& hi,
                                    const Monitor* monitor) const override {
    ARISO_RETURN_IF_ERROR(io_internal::CheckRegion("in-memory volume", shape_, lo, hi, max_bytes_).status());
    ARISO_RETURN_IF_ERROR(CheckCancelled(monitor, "region read"));
    return std::visit(
        [&](const auto& grid) -> absl::StatusOr<Volume> {
          constexpr int D = std::decay_t<decltype(grid)>::kDim;
          std::array<int64_t, D> l{}, h{};
          std::copy_n(lo.begin(), D, l.begin());
          std::copy_n(hi.begin(), D, h.begin());
          ARISO_ASSIGN_OR_RETURN(Grid<D> region, CopyRegion<D>(grid, l, h));
          return Volume(std::move(region));
        },
        volume_);
  }

 private:
  Volume volume_;
  VolumeShape shape_;
  int64_t max_bytes_;
};

// Samples in a file, memory-mapped; the pages a region touched are released
// plane by plane.
class Mapped final : public VolumeSource {
 public:
  Mapped(std::string name, MappedFile file, VolumeShape shape, bool big_endian, int64_t max_bytes)
      : name_(std::move(name)),
        file_(std::move(file)),
        shape_(shape),
        swap_(big_endian != (std::endian::native == std::endian::big)),
        max_bytes_(max_bytes) {}

  const VolumeShape& shape() const override { return shape_; }

  absl::StatusOr<Volume> ReadRegion(const std::array<int64_t, 4>& lo, const std::array<int64_t, 4>& hi,
                                    const Monitor* monitor) const override {
    ARISO_ASSIGN_OR_RETURN(const int64_t bytes, io_internal::CheckRegion(name_, shape_, lo, hi, max_bytes_));
    const size_t size = ScalarSize(shape_.type);
    Samples samples = SamplesOfType(shape_.type, bytes / static_cast<int64_t>(size));
    char* dst = BytesOf(samples);
    ARISO_RETURN_IF_ERROR(CopyBox(file_.data(), shape_, lo, hi, dst, monitor,
                                  [&](int64_t begin, int64_t end) { file_.Release(begin, end); }));
    if (swap_) io_internal::SwapBytes(dst, static_cast<size_t>(bytes) / size, size);
    return io_internal::RegionVolume(shape_, lo, hi, std::move(samples));
  }

 private:
  std::string name_;
  MappedFile file_;
  VolumeShape shape_;
  bool swap_;
  int64_t max_bytes_;
};

// The shape of samples a file describes, with unknown spacings and origins
// as MakeGrid makes them.
VolumeShape FileShape(const std::vector<int64_t>& dims, ScalarType type, const std::vector<double>& spacing,
                      const std::vector<double>& origin) {
  VolumeShape shape;
  shape.dimension = static_cast<int>(dims.size());
  shape.type = type;
  for (size_t a = 0; a < dims.size(); ++a) {
    shape.dims[a] = dims[a];
    shape.spacing[a] = spacing.empty() ? 1.0 : KnownSpacing(spacing[a]);
    shape.origin[a] = origin.empty() ? 0.0 : KnownOrigin(origin[a]);
  }
  return shape;
}

constexpr int64_t kNoLimit = std::numeric_limits<int64_t>::max();

// Whether the file at `path` starts with the NRRD magic.
absl::StatusOr<bool> StartsAsNrrd(const std::string& path) {
  ARISO_ASSIGN_OR_RETURN(io_internal::InputFile file, io_internal::InputFile::Open(path));
  std::array<char, 7> magic{};
  ARISO_ASSIGN_OR_RETURN(const int64_t got, file.Read(magic.data(), static_cast<int64_t>(magic.size())));
  return got == 7 && absl::string_view(magic.data(), 7) == "NRRD000";
}

}  // namespace

template <int D>
std::unique_ptr<VolumeSource> InMemorySource(Grid<D> grid) {
  return std::make_unique<InMemory>(Volume(std::move(grid)), kNoLimit);
}
template std::unique_ptr<VolumeSource> InMemorySource<3>(Grid<3>);
template std::unique_ptr<VolumeSource> InMemorySource<4>(Grid<4>);

absl::StatusOr<std::unique_ptr<VolumeSource>> OpenRawSource(const std::string& path, const RawFormat& format,
                                                            const ReadOptions& options) {
  // The volume may exceed max_bytes (regions may not).
  ARISO_ASSIGN_OR_RETURN(const int64_t bytes, io_internal::CheckRawFormat(path, format, kNoLimit));
  int64_t file_size = 0;
  {
    ARISO_ASSIGN_OR_RETURN(const io_internal::InputFile file, io_internal::InputFile::Open(path));
    file_size = file.size();
  }
  ARISO_RETURN_IF_ERROR(io_internal::CheckRawFileSize(path, format, bytes, file_size));
  ARISO_ASSIGN_OR_RETURN(MappedFile file, MappedFile::Open(path, format.header_bytes, bytes));
  return std::unique_ptr<VolumeSource>(std::make_unique<Mapped>(path, std::move(file),
                                                                FileShape(format.dims, format.type, format.spacing, {}),
                                                                format.big_endian, options.max_bytes));
}

absl::StatusOr<std::unique_ptr<VolumeSource>> OpenVolumeSource(const std::string& path, const ReadOptions& options) {
  if (const std::optional<std::string> zarr = ZarrFolderOf(path)) return OpenZarrSource(*zarr, options);
  std::error_code ec;
  if (!std::filesystem::is_directory(path, ec) && !HasNiftiExtension(path)) {
    ARISO_ASSIGN_OR_RETURN(const bool nrrd, StartsAsNrrd(path));
    if (nrrd) {
      ARISO_ASSIGN_OR_RETURN(const std::optional<io_internal::NrrdRawSamples> raw,
                             io_internal::LocateRawNrrdSamples(path, kNoLimit));
      if (raw) {
        ARISO_ASSIGN_OR_RETURN(MappedFile file, MappedFile::Open(raw->data_path, raw->offset, raw->bytes));
        return std::unique_ptr<VolumeSource>(
            std::make_unique<Mapped>(path, std::move(file), FileShape(raw->dims, raw->type, raw->spacing, raw->origin),
                                     raw->big_endian, options.max_bytes));
      }
    }
  }
  // Formats that are read whole: once, here.
  ARISO_ASSIGN_OR_RETURN(Volume volume, ReadVolume(path, options));
  return std::unique_ptr<VolumeSource>(std::make_unique<InMemory>(std::move(volume), options.max_bytes));
}

}  // namespace ariso
