#include "ariso/volumes/zarr.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <limits>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"
#include "ariso/volumes/zarr_metadata.h"
#include "ariso/volumes/zarr_region.h"

namespace ariso {
namespace {

using zarr_internal::VolumeArray;

// A Zarr array read region by region (volume_source.h).
class ZarrSource final : public VolumeSource {
 public:
  ZarrSource(std::shared_ptr<ZarrStore> store, VolumeArray array, VolumeShape shape, int64_t max_bytes)
      : store_(std::move(store)), array_(std::move(array)), shape_(shape), max_bytes_(max_bytes) {}

  const VolumeShape& shape() const override { return shape_; }

  absl::StatusOr<Volume> ReadRegion(const std::array<int64_t, 4>& lo, const std::array<int64_t, 4>& hi,
                                    const Monitor* monitor) const override {
    ARISO_RETURN_IF_ERROR(io_internal::CheckRegion(array_.meta.name, shape_, lo, hi, max_bytes_).status());
    // The box of the array: grid axis g is array axis kept[dimension - 1 - g];
    // the other array axes have size 1.
    const size_t n = array_.meta.shape.size();
    std::vector<int64_t> box_lo(n, 0), box_hi(n, 1);
    const int d = array_.dimension();
    for (int g = 0; g < d; ++g) {
      const size_t a = array_.kept[static_cast<size_t>(d - 1 - g)];
      box_lo[a] = lo[g];
      box_hi[a] = hi[g];
    }
    ARISO_ASSIGN_OR_RETURN(Samples samples, zarr_internal::ReadArrayBox(*store_, array_.meta, box_lo, box_hi, monitor));
    return io_internal::RegionVolume(shape_, lo, hi, std::move(samples));
  }

 private:
  std::shared_ptr<ZarrStore> store_;
  VolumeArray array_;
  VolumeShape shape_;
  int64_t max_bytes_;
};

std::string RootOf(const std::string& path) {
  std::string root = path;
  while (root.size() > 1 && root.back() == '/') root.pop_back();
  return root;
}

}  // namespace

std::string LocalZarrStore::Name(std::string_view key) const {
  std::string k(key);
  while (!k.empty() && k.back() == '/') k.pop_back();
  if (k.empty()) return root_;
  return absl::StrCat(root_, "/", k);
}

absl::StatusOr<std::optional<int64_t>> LocalZarrStore::Size(std::string_view key) {
  const std::string path = Name(key);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) return std::optional<int64_t>();
    return io_internal::ErrnoStatus(path, "stat", errno);
  }
  if (!S_ISREG(st.st_mode)) return absl::InvalidArgumentError(absl::StrCat(path, ": is not a regular file"));
  return std::optional<int64_t>(static_cast<int64_t>(st.st_size));
}

absl::StatusOr<std::optional<std::string>> LocalZarrStore::Get(std::string_view key, int64_t offset, int64_t length) {
  const std::string path = Name(key);
  auto file = io_internal::InputFile::Open(path);
  if (!file.ok()) {
    if (absl::IsNotFound(file.status())) return std::optional<std::string>();
    return file.status();
  }
  const int64_t size = file->size();
  const int64_t begin = std::min(std::max<int64_t>(0, offset), size);
  const int64_t n = length < 0 ? size - begin : std::min(length, size - begin);
  std::string out(static_cast<size_t>(n), '\0');
  ARISO_RETURN_IF_ERROR(file->Seek(begin));
  ARISO_ASSIGN_OR_RETURN(const int64_t got, file->Read(out.data(), n));
  out.resize(static_cast<size_t>(got));
  return std::optional<std::string>(std::move(out));
}

bool IsZarrFolder(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_directory(path, ec)) return false;
  for (const char* name : {".zarray", ".zgroup", "zarr.json"}) {
    if (std::filesystem::is_regular_file(std::filesystem::path(path) / name, ec)) return true;
  }
  return false;
}

std::optional<std::string> ZarrFolderOf(const std::string& path) {
  if (IsZarrFolder(path)) return path;
  // The metadata file of a Zarr array or group stands for its folder.
  const std::filesystem::path as_path(path);
  const std::string name = as_path.filename().string();
  if (name == ".zarray" || name == ".zgroup" || name == "zarr.json") {
    const std::string folder = as_path.has_parent_path() ? as_path.parent_path().string() : ".";
    if (IsZarrFolder(folder)) return folder;
  }
  return std::nullopt;
}

absl::StatusOr<Volume> ReadZarr(ZarrStore& store, const std::string& prefix, const ReadOptions& options) {
  ARISO_ASSIGN_OR_RETURN(const VolumeArray array, zarr_internal::OpenVolumeArray(store, prefix, options));
  const zarr_internal::ArrayMeta& meta = array.meta;
  const auto bytes = io_internal::CheckedSampleBytes(meta.shape, meta.type, options.max_bytes);
  if (!bytes.ok()) return io_internal::WithPath(meta.name, bytes.status());
  ARISO_RETURN_IF_ERROR(zarr_internal::CheckChunkLimits(meta, options.max_bytes));
  const std::vector<int64_t> zero(meta.shape.size(), 0);
  ARISO_ASSIGN_OR_RETURN(Samples samples, zarr_internal::ReadArrayBox(store, meta, zero, meta.shape, options.monitor));
  auto volume = io_internal::MakeVolume(array.GridDims(), std::move(samples), array.GridSpacing(), array.GridOrigin());
  if (!volume.ok()) return io_internal::WithPath(meta.name, volume.status());
  return volume;
}

absl::StatusOr<Volume> ReadZarr(const std::string& path, const ReadOptions& options) {
  LocalZarrStore store(RootOf(path));
  return ReadZarr(store, "", options);
}

absl::StatusOr<std::unique_ptr<VolumeSource>> OpenZarrSource(std::shared_ptr<ZarrStore> store,
                                                             const std::string& prefix, const ReadOptions& options) {
  ARISO_ASSIGN_OR_RETURN(VolumeArray array, zarr_internal::OpenVolumeArray(*store, prefix, options));
  const zarr_internal::ArrayMeta& meta = array.meta;
  // The volume may exceed max_bytes (regions may not), but its byte count
  // must not overflow.
  const auto bytes = io_internal::CheckedSampleBytes(meta.shape, meta.type, std::numeric_limits<int64_t>::max());
  if (!bytes.ok()) return io_internal::WithPath(meta.name, bytes.status());
  ARISO_RETURN_IF_ERROR(zarr_internal::CheckChunkLimits(meta, options.max_bytes));
  VolumeShape shape;
  shape.dimension = array.dimension();
  shape.type = meta.type;
  const std::vector<int64_t> dims = array.GridDims();
  const std::vector<double> spacing = array.GridSpacing(), origin = array.GridOrigin();
  const std::vector<int64_t>& decoded = meta.sharding ? meta.sharding->inner : meta.chunks;
  for (int g = 0; g < shape.dimension; ++g) {
    shape.dims[g] = dims[g];
    shape.spacing[g] = KnownSpacing(spacing[g]);
    shape.origin[g] = KnownOrigin(origin[g]);
    shape.chunk[g] = decoded[array.kept[static_cast<size_t>(shape.dimension - 1 - g)]];
  }
  return std::unique_ptr<VolumeSource>(
      std::make_unique<ZarrSource>(std::move(store), std::move(array), shape, options.max_bytes));
}

absl::StatusOr<std::unique_ptr<VolumeSource>> OpenZarrSource(const std::string& path, const ReadOptions& options) {
  return OpenZarrSource(std::make_shared<LocalZarrStore>(RootOf(path)), "", options);
}

}  // namespace ariso
