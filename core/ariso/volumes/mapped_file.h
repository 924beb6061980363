// A byte range of a file mapped read-only into memory, whose resident pages
// can be handed back: the storage of the mapped volume sources
// (volume_source.h), which read regions of files larger than memory.
//
// Open checks the file's size before mapping, so a range that the file does
// not hold is an error there (DataLoss) and never a SIGBUS on first touch.
// A file that another process truncates afterwards can still raise SIGBUS,
// as with any mapping.
//
// Memory: address space for the range; the pages that were read stay
// resident (as file pages, counted in VmRSS) until Release drops them.
// Released pages are read again from the page cache (or the disk) when
// touched again, so Release never loses data and is safe while other threads
// read the same pages.
//
//   ARISO_ASSIGN_OR_RETURN(MappedFile file, MappedFile::Open("big.raw", 352, bytes));
//   std::memcpy(dst, file.data() + at, n);
//   file.Release(at, at + n);
#pragma once

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"

namespace ariso::io_internal {

class MappedFile {
 public:
  // Bytes [offset, offset + length) of the file at `path` (length >= 1).
  // DataLoss "PATH: truncated: expected N bytes of samples, got M" when the
  // file ends first; the OS's error when it cannot be opened or mapped.
  static absl::StatusOr<MappedFile> Open(const std::string& path, int64_t offset, int64_t length);

  MappedFile(MappedFile&& other) noexcept;
  MappedFile& operator=(MappedFile&& other) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  // The byte at `offset` of the file.
  const char* data() const { return base_ + (offset_ - map_offset_); }
  int64_t size() const { return length_; }
  // Drops the resident pages that hold bytes [begin, end) of the range
  // (madvise MADV_DONTNEED), widened by kReleaseMargin bytes on both sides
  // (clipped to the range's pages) so that the pages the kernel mapped
  // around the faulting ones go too. Thread-safe.
  void Release(int64_t begin, int64_t end) const;

  // A read fault maps more than its page: fault-around maps the cached
  // pages of the 64 KiB around it, and where the page cache holds large
  // folios (ext4 since Linux 6.16) the whole folio, up to a PMD's 2 MiB.
  // Measured on Linux 6.18 / ext4 (VolumeSource.MappedRegions...): with a
  // 64 KiB margin, 64 regions of a 512 MiB file left 127 MiB resident; with
  // 2 MiB, 12 MiB (the region's 8 MiB and one plane's pages).
  static constexpr int64_t kReleaseMargin = int64_t{2} << 20;

 private:
  MappedFile(char* base, int64_t map_offset, int64_t map_length, int64_t offset, int64_t length)
      : base_(base), map_offset_(map_offset), map_length_(map_length), offset_(offset), length_(length) {}

  char* base_ = nullptr;    // the mapping, which starts at map_offset_ of the file
  int64_t map_offset_ = 0;  // page-aligned
  int64_t map_length_ = 0;
  int64_t offset_ = 0;
  int64_t length_ = 0;
};

}  // namespace ariso::io_internal
