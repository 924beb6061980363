// The server's volumes: the TOML catalog that names them, and loading them.
//
// A catalog is a TOML file with one [[volume]] table per volume; paths are
// relative to the catalog's folder:
//
//   [[volume]]
//   id = "head"                       # [A-Za-z0-9_.-]{1,64}, unique
//   path = "volumes/head.nrrd"        # NRRD, NIfTI or OpenEXR (found by content
//                                     # or extension), a Zarr array or OME-Zarr
//                                     # group folder, a DICOM series' folder, or
//                                     # synth:NAME[:DIMS[:NOISE[:SEED]]]
//   isovalue = 1150                   # optional: the suggested isovalue
//   description = "CT head, quarter"  # optional
//   series = "1.2.840..."             # optional: the Series Instance UID, for a
//                                     # DICOM folder holding several series
//   level = 1                         # optional: the multiscale level of an
//                                     # OME-Zarr group (default 0)
//
//   [[volume]]                        # a headerless raw file
//   id = "scan"
//   path = "scan.raw"
//   dims = [256, 256, 128]            # 3 or 4 sizes: raw only
//   type = "uint16"                   # raw only: uint8 ... float64
//   big_endian = false                # raw only, optional
//   header_bytes = 0                  # raw only, optional
//   spacing = [1.0, 1.0, 2.0]         # raw only, optional
//
// Without a catalog the server serves BuiltinCatalog(): synthetic volumes
// that need no data (3D and 4D).
//
//   ARISO_ASSIGN_OR_RETURN(std::vector<CatalogEntry> entries, ReadCatalog("catalog.toml"));
//   std::vector<LoadResult> loaded = LoadCatalog(entries, "/proc/self/exe");
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/volumes/raw.h"
#include "volume_id.h"  // IsValidVolumeId: the ids a catalog may give

namespace ariso::server {

struct CatalogEntry {
  std::string id;
  std::string path;  // absolute or relative to the working folder, or a synth: spec
  std::optional<RawFormat> raw;
  std::optional<double> isovalue;
  std::string description;
  std::string dicom_series{};  // `series`: which DICOM series of a folder
  int zarr_level = 0;          // `level`: which level of an OME-Zarr group
};

// Errors (InvalidArgument, naming the file and the volume): unreadable or
// malformed TOML, a missing or repeated id, a bad id, a missing path, raw
// keys without both dims and type, values of the wrong type.
absl::StatusOr<std::vector<CatalogEntry>> ReadCatalog(const std::string& path);
// The same from TOML text; relative paths are resolved against `folder`.
absl::StatusOr<std::vector<CatalogEntry>> ParseCatalog(std::string_view toml, const std::string& folder,
                                                       const std::string& name = "<catalog>");

// The volumes served with no catalog: genus2 (3D), marschner-lobb at 128^3
// (3D) and moving-spheres (4D).
std::vector<CatalogEntry> BuiltinCatalog();

struct LoadedVolume {
  CatalogEntry entry;
  Volume volume;
  std::vector<int64_t> histogram;  // kHistogramBins counts (ValueHistogram), 1 KiB
  double seconds = 0;
};
inline constexpr int kHistogramBins = 128;

struct LoadResult {
  std::string id;
  absl::StatusOr<std::shared_ptr<const LoadedVolume>> volume;
};

// Loads every entry, several at a time (TBB), in catalog order. Each file
// is read by a process of its own, `reader kReadEntryFlag TOML` (an
// ariso-server, whose main hands that to ServeEntryRead; see
// ariso/volumes/isolated_read.h: the volume's bytes pass through a pipe, so a
// volume briefly takes twice its size on the machine while it loads). Each
// failure is kept with its id, a reader that crashed included; the others
// still load.
std::vector<LoadResult> LoadCatalog(const std::vector<CatalogEntry>& entries, const std::string& reader);

// The reader process's side: reads the one entry of `toml`, answers its
// parent and ends (2: `toml` is not one entry).
inline constexpr std::string_view kReadEntryFlag = "--read-catalog-entry";
int ServeEntryRead(const std::string& toml);

}  // namespace ariso::server
