// The sharded Zarr v3 writer of zarr.h (WriteZarr).
#include <zlib.h>
#include <zstd.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"
#include "ariso/volumes/zarr.h"
#include "ariso/volumes/zarr_region.h"

namespace ariso {
namespace {

using json = nlohmann::json;
using io_internal::Quote;
using zarr_internal::ChunkCount;
using zarr_internal::ElementCount;
using zarr_internal::kEmptyEntry;
using zarr_internal::kMaxChunks;
using zarr_internal::Next;

absl::Status MakeFolder(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) return absl::PermissionDeniedError(absl::StrCat(path, ": cannot create the folder: ", ec.message()));
  return absl::OkStatus();
}

absl::StatusOr<std::string> Compress(std::string_view raw, const std::string& codec, const std::string& where) {
  if (codec == "zstd") {
    std::string out(ZSTD_compressBound(raw.size()), '\0');
    const size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), 3);
    if (ZSTD_isError(n)) return absl::InternalError(absl::StrCat(where, ": zstd: ", ZSTD_getErrorName(n)));
    out.resize(n);
    return out;
  }
  z_stream zs{};
  if (deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    return absl::ResourceExhaustedError("cannot initialize zlib");
  }
  std::string out(deflateBound(&zs, static_cast<uLong>(raw.size())), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(raw.data()));
  zs.avail_in = static_cast<uInt>(raw.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int ret = deflate(&zs, Z_FINISH);
  const size_t n = out.size() - zs.avail_out;
  deflateEnd(&zs);
  if (ret != Z_STREAM_END) return absl::InternalError(absl::StrCat(where, ": deflate failed"));
  out.resize(n);
  return out;
}

template <int D>
absl::Status WriteZarrGrid(const Grid<D>& grid, const std::string& path, const ZarrWriteOptions& options) {
  if (options.chunk < 1 || options.chunks_per_shard < 1 || options.chunk > 1024 || options.chunks_per_shard > 64) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": chunk ", options.chunk, " and chunks per shard ",
                                                   options.chunks_per_shard, " must be in 1..1024 and 1..64"));
  }
  if (options.codec != "zstd" && options.codec != "gzip") {
    return absl::InvalidArgumentError(absl::StrCat(path, ": codec ", Quote(options.codec), " is not zstd or gzip"));
  }
  std::error_code ec;
  if (std::filesystem::exists(path, ec) &&
      (!std::filesystem::is_directory(path, ec) || !std::filesystem::is_empty(path, ec))) {
    return absl::AlreadyExistsError(absl::StrCat(path, ": exists; a Zarr store is written to a new folder"));
  }
  const size_t n = D;
  std::vector<int64_t> shape(n), inner(n), shard(n);
  std::vector<double> scale(n), translation(n);
  json axes = json::array();
  for (size_t a = 0; a < n; ++a) {
    const size_t g = n - 1 - a;  // grid axis of array axis a
    shape[a] = grid.dims[g];
    scale[a] = grid.spacing[g];
    translation[a] = grid.origin[g];
    const bool time = D == 4 && a == 0;
    inner[a] = time ? 1 : options.chunk;
    shard[a] = time ? 1 : options.chunk * options.chunks_per_shard;
    static const char* kNames[] = {"x", "y", "z", "t"};
    axes.push_back({{"name", kNames[g]}, {"type", time ? "time" : "space"}});
  }
  json group = {{"zarr_format", 3},
                {"node_type", "group"},
                {"attributes",
                 {{"ome",
                   {{"version", "0.5"},
                    {"multiscales",
                     {{{"name", "ariso"},
                       {"axes", axes},
                       {"datasets",
                        {{{"path", "0"},
                          {"coordinateTransformations",
                           {{{"type", "scale"}, {"scale", scale}},
                            {{"type", "translation"}, {"translation", translation}}}}}}}}}}}}}}};
  json inner_codecs = {{{"name", "bytes"}, {"configuration", {{"endian", "little"}}}}};
  if (options.codec == "zstd") {
    inner_codecs.push_back({{"name", "zstd"}, {"configuration", {{"level", 3}, {"checksum", false}}}});
  } else {
    inner_codecs.push_back({{"name", "gzip"}, {"configuration", {{"level", 6}}}});
  }
  json dimension_names = json::array();
  for (const json& axis : axes) dimension_names.push_back(axis["name"]);
  json array = {
      {"zarr_format", 3},
      {"node_type", "array"},
      {"shape", shape},
      {"data_type", std::string(ScalarName(grid.type()))},
      {"chunk_grid", {{"name", "regular"}, {"configuration", {{"chunk_shape", shard}}}}},
      {"chunk_key_encoding", {{"name", "default"}, {"configuration", {{"separator", "/"}}}}},
      {"fill_value", 0},
      {"codecs",
       {{{"name", "sharding_indexed"},
         {"configuration",
          {{"chunk_shape", inner},
           {"codecs", inner_codecs},
           {"index_codecs", {{{"name", "bytes"}, {"configuration", {{"endian", "little"}}}}, {{"name", "crc32c"}}}},
           {"index_location", "end"}}}}}},
      {"dimension_names", dimension_names},
      {"attributes", json::object()}};
  ARISO_RETURN_IF_ERROR(MakeFolder(path + "/0"));
  {
    ARISO_ASSIGN_OR_RETURN(io_internal::OutputFile f, io_internal::OutputFile::Open(path + "/zarr.json"));
    const std::string text = group.dump(2) + "\n";
    ARISO_RETURN_IF_ERROR(f.Write(text.data(), text.size()));
    ARISO_RETURN_IF_ERROR(f.Close());
  }
  {
    ARISO_ASSIGN_OR_RETURN(io_internal::OutputFile f, io_internal::OutputFile::Open(path + "/0/zarr.json"));
    const std::string text = array.dump(2) + "\n";
    ARISO_RETURN_IF_ERROR(f.Write(text.data(), text.size()));
    ARISO_RETURN_IF_ERROR(f.Close());
  }
  const size_t size = ScalarSize(grid.type());
  const char* src = grid.Visit([](const auto& v) { return reinterpret_cast<const char*>(v.data()); });
  std::vector<int64_t> shard_counts, per_shard, inner_counts;
  const int64_t entries = ChunkCount(shard, inner, &per_shard);
  if (ChunkCount(shape, shard, &shard_counts) < 0 || entries < 0) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": more than ", kMaxChunks, " shards"));
  }
  const int64_t inner_count = ElementCount(inner);
  std::string raw(static_cast<size_t>(inner_count) * size, '\0');
  std::vector<int64_t> sidx(n, 0);
  do {
    std::string body;
    std::vector<uint64_t> index(2 * static_cast<size_t>(entries), kEmptyEntry);
    std::vector<int64_t> iidx(n, 0);
    int64_t e = 0;
    do {
      std::vector<int64_t> origin(n), extent(n);
      bool inside = true;
      for (size_t a = 0; a < n; ++a) {
        origin[a] = sidx[a] * shard[a] + iidx[a] * inner[a];
        extent[a] = std::min(inner[a], shape[a] - origin[a]);
        inside = inside && extent[a] > 0;
      }
      const int64_t entry = e++;
      if (!inside) continue;
      // Gather the inner chunk (C order over `inner`, zero padded).
      std::fill(raw.begin(), raw.end(), '\0');
      std::vector<int64_t> row(n, 0);
      bool any = false;
      while (true) {
        int64_t s = 0, d = 0;
        for (size_t a = 0; a < n; ++a) {
          s = s * shape[a] + origin[a] + row[a];
          d = d * inner[a] + row[a];
        }
        const size_t bytes = static_cast<size_t>(extent[n - 1]) * size;
        std::memcpy(raw.data() + static_cast<size_t>(d) * size, src + static_cast<size_t>(s) * size, bytes);
        for (size_t b = 0; b < bytes && !any; ++b) any = raw[static_cast<size_t>(d) * size + b] != '\0';
        size_t a = n - 1;
        while (a-- > 0) {
          if (++row[a] < extent[a]) break;
          row[a] = 0;
        }
        if (a == static_cast<size_t>(-1)) break;
      }
      if (!any) continue;  // all fill: an empty entry
      if constexpr (std::endian::native == std::endian::big)
        io_internal::SwapBytes(raw.data(), static_cast<size_t>(inner_count), size);
      ARISO_ASSIGN_OR_RETURN(const std::string packed, Compress(raw, options.codec, path));
      index[2 * entry] = body.size();
      index[2 * entry + 1] = packed.size();
      body += packed;
    } while (Next(iidx, per_shard));
    if (!body.empty()) {
      std::string table(index.size() * 8, '\0');
      std::memcpy(table.data(), index.data(), table.size());
      if constexpr (std::endian::native == std::endian::big) io_internal::SwapBytes(table.data(), index.size(), 8);
      const uint32_t crc = Crc32c(table);
      for (int i = 0; i < 4; ++i) table.push_back(static_cast<char>(crc >> (8 * i)));
      body += table;
      std::string key = path + "/0/c";
      for (size_t a = 0; a + 1 < n; ++a) absl::StrAppend(&key, "/", sidx[a]);
      ARISO_RETURN_IF_ERROR(MakeFolder(key));
      absl::StrAppend(&key, "/", sidx[n - 1]);
      ARISO_ASSIGN_OR_RETURN(io_internal::OutputFile f, io_internal::OutputFile::Open(key));
      ARISO_RETURN_IF_ERROR(f.Write(body.data(), body.size()));
      ARISO_RETURN_IF_ERROR(f.Close());
    }
  } while (Next(sidx, shard_counts));
  return absl::OkStatus();
}

}  // namespace

template <int D>
absl::Status WriteZarr(const Grid<D>& grid, const std::string& path, const ZarrWriteOptions& options) {
  return WriteZarrGrid(grid, path, options);
}
template absl::Status WriteZarr<3>(const Grid<3>&, const std::string&, const ZarrWriteOptions&);
template absl::Status WriteZarr<4>(const Grid<4>&, const std::string&, const ZarrWriteOptions&);

absl::Status WriteZarr(const Volume& volume, const std::string& path, const ZarrWriteOptions& options) {
  return std::visit([&](const auto& grid) { return WriteZarrGrid(grid, path, options); }, volume);
}

}  // namespace ariso
