// DICOM series: a folder of the slices of one series (what scanners and
// PACS export), read through Debian's GDCM (libgdcm-dev).
//
// ReadDicomSeries(folder):
//   - the folder's DICOM Part 10 files ("DICM" after a 128-byte preamble;
//     other files are skipped) must each pass ariso's walk of their
//     structure (dicom_structure.h) before GDCM reads any: a malformed one
//     is an error that names it and the byte where it goes wrong; GDCM then
//     runs in a child process (isolated_read.h), so that its assertions
//     on damaged compressed data end the child, not the caller, with an
//     error that names the file it was reading;
//   - the files are grouped by Series
//     Instance UID; several series are an error that lists them (UID, slice
//     count, description) unless ReadOptions::dicom_series picks one;
//   - slices are sorted by Image Position (Patient) along the slice normal
//     (row x column direction of Image Orientation), not by file name; all
//     must share the orientation, rows and columns; two at one position, a
//     stack that is not perpendicular to its slices (gantry tilt) or unequal
//     gaps (a missing slice) are errors that say where;
//   - pixel data are decoded by GDCM in any transfer syntax it decodes
//     (uncompressed, RLE, JPEG, JPEG-LS, JPEG 2000); one sample per pixel of
//     8, 16 or 32 bits (BitsStored below BitsAllocated is masked, and sign
//     extended when signed); color and multi-frame images are refused;
//     MONOCHROME1 (white is low) is read as stored, not inverted;
//   - Rescale Slope / Intercept (to Hounsfield units for CT): samples stay
//     as stored when every slice has (1, 0); become int16 when every slope
//     is 1, every intercept a whole number and the results fit (the usual
//     CT); float32 otherwise (each slice with its own pair);
//   - spacing: Pixel Spacing (columns, rows) and the gap between slice
//     positions; origin: the first slice's position; Grid::index_to_world:
//     position + i dx row + j dy column + k dz normal, in the patient's
//     coordinates (DICOM's LPS, millimetres).
// Errors name the folder or the file and the problem. Memory: the samples
// grow slice by slice as GDCM decodes them (an uncompressed slice must be
// as long as its header says); at most ReadOptions::max_bytes.
//
//   ReadOptions o;  o.dicom_series = "1.2.840.113619.2.55.3...";
//   ARISO_ASSIGN_OR_RETURN(Volume v, ReadDicomSeries("/data/ct/series7/", o));
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "ariso/base/grid.h"
#include "ariso/volumes/io_common.h"

namespace ariso {

absl::StatusOr<Volume> ReadDicomSeries(const std::string& folder, const ReadOptions& options = {});

}  // namespace ariso
