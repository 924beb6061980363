// The structure of a DICOM Part 10 file, walked by ariso before GDCM reads
// it. Debian's GDCM is built with its assertions on, and files whose
// structure is broken reach some of them: an abort that no caller can
// catch. So the series reader (dicom_series.h) gives GDCM only files that
// pass this walk, which checks:
//   - a 128-byte preamble and "DICM" (IsDicomPart10; files without them are
//     not DICOM to ariso, GDCM's guessing path for them included);
//   - the file meta group: explicit VR little endian elements of group
//     0002 in ascending order, each a known VR with a defined, even length
//     inside the file, among them a Transfer Syntax UID (0002,0010) that
//     ariso reads: implicit VR little endian, explicit VR little or big
//     endian, RLE, JPEG (baseline, extended, lossless), JPEG-LS, JPEG 2000
//     (deflated data sets and video are refused); a group length
//     (0002,0000) that ends where the group ends; a data set after it;
//   - the data set, in the transfer syntax's byte order and VR form: tags
//     ascending, no item tags (nor byte-swapped ones) outside sequences,
//     every defined length even and inside its parent, undefined lengths
//     only on sequences (SQ, or UN whose items are implicit VR) and on
//     compressed pixel data (7FE0,0010, OB or OW, in a compressed syntax
//     only), each closed by its delimiter; a sequence's items
//     (FFFE,E000) are data sets walked the same way, at most 16 deep; a
//     defined-length value that opens with an item tag where the syntax
//     cannot say it is a sequence (implicit VR, UN) is walked as one, as
//     GDCM's dictionary would read it; compressed pixel data are an offset
//     table and at least one fragment, each of defined length;
//   - the image pixel module of the top data set, where GDCM builds its
//     pixel format from it: one sample per pixel (ariso reads grayscale),
//     Bits Allocated 8, 16 or 32, Bits Stored 1 to Bits Allocated, High Bit
//     Bits Stored - 1, Pixel Representation 0 or 1, Rows and Columns at
//     least 1, a Photometric Interpretation MONOCHROME1 or MONOCHROME2, one
//     frame; uncompressed pixel data of exactly Rows x Columns samples
//     (padded to even), compressed ones of at most 16 bits.
// What this walk cannot rule out is damage inside compressed pixel data,
// on which GDCM's codecs assert too: the reader runs GDCM in a child
// process (isolated_read.h), and this walk gives the errors that say what
// is wrong before GDCM sees the file.
// Errors (InvalidArgument; DataLoss for pixel data of the wrong size) say
// what is wrong and at which byte; callers add the file's name. The walk reads the bytes once and allocates nothing per
// element.
//
//   if (IsDicomPart10(head)) ARISO_RETURN_IF_ERROR(CheckDicomStructure(bytes));
#pragma once

#include "absl/strings/string_view.h"

#include "absl/status/status.h"

namespace ariso {

// Whether a file that opens with `head` (its first 132 bytes, or all of a
// shorter file) claims to be DICOM Part 10: "DICM" after the preamble.
bool IsDicomPart10(absl::string_view head);

// OK when `bytes`, a whole file, pass the walk above.
absl::Status CheckDicomStructure(absl::string_view bytes);

}  // namespace ariso
