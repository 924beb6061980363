#include "catalog.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <type_traits>

#include <tbb/parallel_for.h>
#include <toml++/toml.h>

#include "absl/strings/str_cat.h"
#include "ariso/base/synthetic.h"
#include "ariso/base/value_histogram.h"
#include "ariso/volumes/file_bytes.h"
#include "ariso/volumes/isolated_read.h"
#include "ariso/volumes/volume_io.h"

namespace ariso::server {
namespace {

// A TOML integer (not a float: toml++ converts 6e84 to an integer with
// undefined behaviour, found by fuzz/catalog_fuzz.cc).
std::optional<int64_t> WholeNumber(const toml::node& n) {
  if (const toml::value<int64_t>* v = n.as_integer()) return v->get();
  return std::nullopt;
}

template <class T>
absl::StatusOr<std::vector<T>> NumberArray(const toml::table& t, std::string_view key, const std::string& where) {
  static_assert(std::is_same_v<T, int64_t> || std::is_floating_point_v<T>);
  std::vector<T> out;
  const toml::array* a = t[key].as_array();
  if (a == nullptr)
    return absl::InvalidArgumentError(absl::StrCat(where, ": '", std::string(key), "' must be an array of numbers"));
  for (const toml::node& n : *a) {
    std::optional<T> v;
    if constexpr (std::is_integral_v<T>) {
      v = WholeNumber(n);
    } else {
      v = n.value<T>();
    }
    if (!v) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": '", std::string(key), "' must be an array of ",
                                                     std::is_integral_v<T> ? "whole numbers" : "numbers"));
    }
    out.push_back(*v);
  }
  return out;
}

absl::StatusOr<CatalogEntry> ParseEntry(const toml::table& t, const std::string& folder, const std::string& where) {
  CatalogEntry e;
  const std::optional<std::string> id = t["id"].value<std::string>();
  if (!id) return absl::InvalidArgumentError(absl::StrCat(where, ": needs id = \"...\""));
  e.id = *id;
  if (!IsValidVolumeId(e.id)) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": id '", e.id, "' must be 1-64 characters of A-Z a-z 0-9 _ . -"));
  }
  const std::string at = absl::StrCat(where, " (id '", e.id, "')");
  const std::optional<std::string> path = t["path"].value<std::string>();
  if (!path || path->empty()) return absl::InvalidArgumentError(absl::StrCat(at, ": needs path = \"...\""));
  if (IsSyntheticSpec(*path)) {
    e.path = *path;
  } else {
    const std::filesystem::path p(*path);
    e.path = p.is_absolute() ? p.string() : (std::filesystem::path(folder) / p).lexically_normal().string();
  }
  if (t.contains("isovalue")) {
    e.isovalue = t["isovalue"].value<double>();
    if (!e.isovalue || !std::isfinite(*e.isovalue)) {
      return absl::InvalidArgumentError(absl::StrCat(at, ": isovalue must be a finite number"));
    }
  }
  if (t.contains("series")) {
    std::optional<std::string> s = t["series"].value<std::string>();
    if (!s || s->empty()) return absl::InvalidArgumentError(absl::StrCat(at, ": series must be a Series Instance UID"));
    e.dicom_series = *s;
  }
  if (t.contains("level")) {
    std::optional<int64_t> level = WholeNumber(*t.get("level"));
    if (!level || *level < 0 || *level > 1000) {
      return absl::InvalidArgumentError(absl::StrCat(at, ": level must be an OME-Zarr level, a whole number >= 0"));
    }
    e.zarr_level = static_cast<int>(*level);
  }
  if (t.contains("description")) {
    std::optional<std::string> d = t["description"].value<std::string>();
    if (!d) return absl::InvalidArgumentError(absl::StrCat(at, ": description must be a string"));
    e.description = *d;
  }
  const bool raw = t.contains("dims") || t.contains("type");
  if (!raw) {
    for (std::string_view key : {"big_endian", "header_bytes", "spacing"}) {
      if (t.contains(key))
        return absl::InvalidArgumentError(
            absl::StrCat(at, ": '", std::string(key), "' is for raw files (with dims and type)"));
    }
    return e;
  }
  if (!t.contains("dims") || !t.contains("type")) {
    return absl::InvalidArgumentError(absl::StrCat(at, ": a raw file needs both dims and type"));
  }
  RawFormat& f = e.raw.emplace();
  auto dims = NumberArray<int64_t>(t, "dims", at);
  if (!dims.ok()) return dims.status();
  f.dims = *dims;
  const std::optional<std::string> type = t["type"].value<std::string>();
  if (!type) return absl::InvalidArgumentError(absl::StrCat(at, ": type must be a string like \"uint16\""));
  auto parsed = ParseScalarType(*type);
  if (!parsed.ok()) return absl::InvalidArgumentError(absl::StrCat(at, ": ", parsed.status().message()));
  f.type = *parsed;
  if (t.contains("big_endian")) {
    std::optional<bool> b = t["big_endian"].value<bool>();
    if (!b) return absl::InvalidArgumentError(absl::StrCat(at, ": big_endian must be true or false"));
    f.big_endian = *b;
  }
  if (t.contains("header_bytes")) {
    std::optional<int64_t> h = WholeNumber(*t.get("header_bytes"));
    if (!h || *h < 0) return absl::InvalidArgumentError(absl::StrCat(at, ": header_bytes must be a count >= 0"));
    f.header_bytes = *h;
  }
  if (t.contains("spacing")) {
    auto spacing = NumberArray<double>(t, "spacing", at);
    if (!spacing.ok()) return spacing.status();
    f.spacing = *spacing;
  }
  return e;
}

}  // namespace

absl::StatusOr<std::vector<CatalogEntry>> ParseCatalog(std::string_view text, const std::string& folder,
                                                       const std::string& name) {
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    const auto& where = e.source().begin;
    return absl::InvalidArgumentError(
        absl::StrCat(name, ":", where.line, ":", where.column, ": ", std::string(e.description())));
  }
  for (const auto& [key, node] : root) {
    if (key.str() != "volume") {
      return absl::InvalidArgumentError(
          absl::StrCat(name, ": unknown key '", std::string(key.str()), "' (only [[volume]] tables)"));
    }
  }
  const toml::array* volumes = root["volume"].as_array();
  if (volumes == nullptr || volumes->empty()) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": no [[volume]] tables"));
  }
  std::vector<CatalogEntry> entries;
  std::set<std::string> ids;
  for (size_t i = 0; i < volumes->size(); ++i) {
    const std::string where = absl::StrCat(name, ": volume ", i + 1);
    const toml::table* t = (*volumes)[i].as_table();
    if (t == nullptr) return absl::InvalidArgumentError(absl::StrCat(where, " is not a table"));
    for (const auto& [key, node] : *t) {
      static const std::set<std::string, std::less<>> kKeys = {"id",           "path",    "isovalue", "description",
                                                               "series",       "dims",    "type",     "big_endian",
                                                               "header_bytes", "spacing", "level"};
      if (!kKeys.contains(key.str())) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": unknown key '", std::string(key.str()), "'"));
      }
    }
    auto entry = ParseEntry(*t, folder, where);
    if (!entry.ok()) return entry.status();
    if (!ids.insert(entry->id).second) {
      return absl::InvalidArgumentError(absl::StrCat(where, ": id '", entry->id, "' is used twice"));
    }
    entries.push_back(std::move(*entry));
  }
  return entries;
}

absl::StatusOr<std::vector<CatalogEntry>> ReadCatalog(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return absl::NotFoundError(absl::StrCat(path, ": no such catalog file"));
  }
  absl::StatusOr<std::string> text = ReadFileBytes(path);
  if (!text.ok()) return text.status();
  const std::string folder = std::filesystem::absolute(path, ec).parent_path().string();
  return ParseCatalog(*text, folder, path);
}

std::vector<CatalogEntry> BuiltinCatalog() {
  return {
      {.id = "genus2",
       .path = "synth:genus2",
       .raw = std::nullopt,
       .isovalue = 0.0,
       .description = "two rings fused at x = 0 (Euler -2), 96x64x64"},
      {.id = "marschner-lobb",
       .path = "synth:marschner-lobb:128",
       .raw = std::nullopt,
       .isovalue = 0.5,
       .description = "Marschner-Lobb test signal, 128^3"},
      {.id = "moving-spheres",
       .path = "synth:moving-spheres",
       .raw = std::nullopt,
       .isovalue = 0.5,
       .description = "4D: two metaballs that merge and split over time, 48^3 x 24"},
  };
}

namespace {

// An entry as the catalog TOML that ParseCatalog reads back.
std::string EntryToml(const CatalogEntry& e) {
  toml::table v{{"id", e.id}, {"path", e.path}};
  if (!e.dicom_series.empty()) v.insert("series", e.dicom_series);
  if (e.zarr_level != 0) v.insert("level", int64_t{e.zarr_level});
  if (e.raw) {
    toml::array dims, spacing;
    for (int64_t d : e.raw->dims) dims.push_back(d);
    for (double d : e.raw->spacing) spacing.push_back(d);
    v.insert("dims", dims);
    v.insert("type", std::string(ScalarName(e.raw->type)));
    v.insert("big_endian", e.raw->big_endian);
    v.insert("header_bytes", e.raw->header_bytes);
    if (!e.raw->spacing.empty()) v.insert("spacing", spacing);
  }
  std::ostringstream out;
  out << toml::table{{"volume", toml::array{v}}};
  return out.str();
}

absl::StatusOr<Volume> ReadEntryFile(const CatalogEntry& e, const ReadOptions& options) {
  ReadOptions o = options;
  o.zarr_level = e.zarr_level;
  return e.raw ? ReadRaw(e.path, *e.raw, o) : ReadVolume(e.path, o);
}

}  // namespace

std::vector<LoadResult> LoadCatalog(const std::vector<CatalogEntry>& entries, const std::string& reader) {
  std::vector<LoadResult> results(entries.size());
  tbb::parallel_for(size_t{0}, entries.size(), [&](size_t i) {
    const CatalogEntry& e = entries[i];
    const auto start = std::chrono::steady_clock::now();
    // Files are read by a reader process of their own: a reader library
    // that crashes on one fails that volume, not the server.
    absl::StatusOr<Volume> volume = IsSyntheticSpec(e.path)
                                        ? ParseSyntheticSpec(e.path)
                                        : ReadInNewProcess(e.path, {reader, std::string(kReadEntryFlag), EntryToml(e)},
                                                           {.dicom_series = e.dicom_series});
    results[i].id = e.id;
    if (!volume.ok()) {
      results[i].volume = volume.status();
      return;
    }
    auto loaded = std::make_shared<LoadedVolume>();
    loaded->entry = e;
    loaded->volume = std::move(*volume);
    loaded->histogram =
        std::visit([](const auto& g) { return ValueHistogram(g.samples, g.range, kHistogramBins); }, loaded->volume);
    loaded->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    results[i].volume = std::shared_ptr<const LoadedVolume>(std::move(loaded));
  });
  return results;
}

int ServeEntryRead(const std::string& toml) {
  auto entries = ParseCatalog(toml, "", "<entry>");
  if (!entries.ok() || entries->size() != 1) {
    std::fprintf(stderr, "ariso-server %s: not one catalog entry\n", std::string(kReadEntryFlag).c_str());
    return 2;
  }
  const CatalogEntry& e = entries->front();
  ServeIsolatedRead([&](const ReadOptions& o) { return ReadEntryFile(e, o); }, {.dicom_series = e.dicom_series});
}

}  // namespace ariso::server
