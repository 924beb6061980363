#include "ariso/volumes/mapped_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <utility>

#include "absl/strings/str_cat.h"
#include "ariso/volumes/io_common.h"

namespace ariso::io_internal {

absl::StatusOr<MappedFile> MappedFile::Open(const std::string& path, int64_t offset, int64_t length) {
  if (offset < 0 || length < 1) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": cannot map ", length, " bytes at ", offset));
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return ErrnoStatus(path, "open", errno);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) return ErrnoStatus(path, "stat", errno);
  if (!S_ISREG(st.st_mode)) return absl::InvalidArgumentError(absl::StrCat(path, ": is not a regular file"));
  const auto file_size = static_cast<int64_t>(st.st_size);
  // Checked before mapping: touching a page beyond the end of the file
  // raises SIGBUS.
  if (offset > file_size || length > file_size - offset) {
    return absl::DataLossError(absl::StrCat(path, ": truncated: expected ", length, " bytes of samples, got ",
                                            std::max<int64_t>(0, file_size - offset)));
  }
  const int64_t page = ::sysconf(_SC_PAGESIZE);
  const int64_t map_offset = offset / page * page;
  const int64_t map_length = offset + length - map_offset;
  void* base = ::mmap(nullptr, static_cast<size_t>(map_length), PROT_READ, MAP_SHARED, fd, map_offset);
  if (base == MAP_FAILED) return ErrnoStatus(path, "map", errno);
  return MappedFile(static_cast<char*>(base), map_offset, map_length, offset, length);
}

MappedFile::MappedFile(MappedFile&& other) noexcept
    : base_(std::exchange(other.base_, nullptr)),
      map_offset_(other.map_offset_),
      map_length_(other.map_length_),
      offset_(other.offset_),
      length_(other.length_) {}

MappedFile& MappedFile::operator=(MappedFile&& other) noexcept {
  if (this != &other) {
    if (base_ != nullptr) ::munmap(base_, static_cast<size_t>(map_length_));
    base_ = std::exchange(other.base_, nullptr);
    map_offset_ = other.map_offset_;
    map_length_ = other.map_length_;
    offset_ = other.offset_;
    length_ = other.length_;
  }
  return *this;
}

MappedFile::~MappedFile() {
  if (base_ != nullptr) ::munmap(base_, static_cast<size_t>(map_length_));
}

void MappedFile::Release(int64_t begin, int64_t end) const {
  // In mapping coordinates, widened by kReleaseMargin on both sides to whole
  // pages, and clipped to the mapping.
  static const int64_t page = ::sysconf(_SC_PAGESIZE);
  const int64_t shift = offset_ - map_offset_;
  const int64_t from = std::max<int64_t>(0, (begin + shift - kReleaseMargin) / page * page);
  const int64_t to = std::min(map_length_, (end + shift + kReleaseMargin + page - 1) / page * page);
  if (to <= from) return;
  // Advice only: a failure leaves the pages resident, nothing else.
  (void)::madvise(base_ + from, static_cast<size_t>(to - from), MADV_DONTNEED);
}

}  // namespace ariso::io_internal
