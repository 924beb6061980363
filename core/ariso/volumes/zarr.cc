#include "ariso/volumes/zarr.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"
#include "ariso/volumes/zarr_metadata.h"
#include "ariso/volumes/zarr_region.h"

namespace ariso {
namespace {

using zarr_internal::VolumeArray;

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

}  // namespace ariso
