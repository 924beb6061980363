// Options for the volume readers, and the building blocks they share.
//
// ReadOptions is public: every reader (ReadNrrd, ReadRaw, ReadExrVolume,
// ReadZarr, ReadVolume) takes one. `max_bytes` bounds the decoded sample bytes: a file
// whose header asks for more fails with InvalidArgument before anything is
// allocated. `monitor` receives Progress("read", fraction) while samples are
// read and may cancel the read (absl::CancelledError).
//
//   ReadOptions options;
//   options.max_bytes = int64_t{1} << 30;  // refuse volumes above 1 GiB
//   ARISO_ASSIGN_OR_RETURN(Volume v, ReadVolume("head.nrrd", options));
//
// Everything in namespace `io_internal` is for the readers and writers in
// this library (file access with errors that name the file, sample buffers
// that grow only as data arrives, byte order); it is not a stable API.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "ariso/base/grid.h"
#include "ariso/base/monitor.h"
#include "ariso/base/scalar_type.h"

namespace ariso {

struct ReadOptions {
  // Upper bound on the decoded sample bytes of one volume.
  int64_t max_bytes = int64_t{32} << 30;
  // Optional progress sink and cancellation source (stage "read").
  const Monitor* monitor = nullptr;
  // A DICOM folder with several series: the Series Instance UID to read.
  std::string dicom_series{};
  // An OME-Zarr group: the index of the multiscale level to read (0 is the
  // full resolution).
  int zarr_level = 0;
};

namespace io_internal {

// `status` with "path: " in front of its message (same code).
absl::Status WithPath(const std::string& path, const absl::Status& status);

// A status for a failed open/read/write of `path`, from errno.
absl::Status ErrnoStatus(const std::string& path, std::string_view action, int error);

// Printable, shortened form of untrusted text for error messages.
std::string Quote(absl::string_view text);

// A binary file opened for reading. Errors name the path.
class InputFile {
 public:
  static absl::StatusOr<InputFile> Open(const std::string& path);

  const std::string& path() const { return path_; }
  int64_t size() const { return size_; }
  int64_t position() const;
  absl::Status Seek(int64_t offset);
  // Reads up to `n` bytes; returns how many were read (fewer only at the end
  // of the file).
  absl::StatusOr<int64_t> Read(char* dst, int64_t n);
  // Reads a line without its "\n" (and "\r"). Returns false at the end of the
  // file when nothing was read; InvalidArgument for a line longer than
  // `max_length` bytes.
  absl::StatusOr<bool> ReadLine(std::string& line, size_t max_length);

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  InputFile(std::string path, std::FILE* file, int64_t size) : path_(std::move(path)), file_(file), size_(size) {}

  std::string path_;
  std::unique_ptr<std::FILE, Closer> file_;
  int64_t size_ = 0;
};

// A binary file opened for writing (created or truncated). Errors name the
// path. Close() must be called to learn whether everything reached the disk.
class OutputFile {
 public:
  static absl::StatusOr<OutputFile> Open(const std::string& path);

  const std::string& path() const { return path_; }
  absl::Status Write(const void* data, size_t n);
  // Writes over the bytes at `offset` (already written), then goes on at the end.
  absl::Status WriteAt(int64_t offset, const void* data, size_t n);
  absl::Status Close();

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  OutputFile(std::string path, std::FILE* file) : path_(std::move(path)), file_(file) {}

  std::string path_;
  std::unique_ptr<std::FILE, Closer> file_;
};

// Reports Progress("read", done / total) to an optional monitor, at most
// about once per percent, and turns Cancelled() into absl::CancelledError.
class ReadProgress {
 public:
  ReadProgress(const Monitor* monitor, int64_t total) : monitor_(monitor), total_(total) {}
  absl::Status Update(int64_t done);

 private:
  const Monitor* monitor_;
  int64_t total_;
  int64_t last_reported_ = -1;
};

// f(T{}) for the sample type T that `type` names.
template <class F>
decltype(auto) WithScalarType(ScalarType type, F&& f) {
  switch (type) {
    case ScalarType::kUint8: return f(uint8_t{});
    case ScalarType::kInt8: return f(int8_t{});
    case ScalarType::kUint16: return f(uint16_t{});
    case ScalarType::kInt16: return f(int16_t{});
    case ScalarType::kUint32: return f(uint32_t{});
    case ScalarType::kInt32: return f(int32_t{});
    case ScalarType::kFloat32: return f(float{});
    case ScalarType::kFloat64: return f(double{});
  }
  return f(uint8_t{});
}

// Reverses the bytes of each of `count` values of `size` bytes (2, 4 or 8;
// other sizes are left as they are) at `p`: between byte orders.
void SwapBytes(char* p, size_t count, size_t size);

// Bytes of `count` samples of `type` given per-axis sizes, with overflow
// checks; InvalidArgument (naming the sizes) when a size is < 1 or the bytes
// exceed `max_bytes`.
absl::StatusOr<int64_t> CheckedSampleBytes(std::span<const int64_t> dims, ScalarType type, int64_t max_bytes);

// The samples of a volume being read. Storage grows only when asked, in
// whole samples and never beyond the declared total, so a header that lies
// about its size costs no more memory than the data that really arrives.
class SampleBuffer {
 public:
  SampleBuffer(ScalarType type, int64_t total_bytes);

  int64_t total_bytes() const { return total_bytes_; }
  int64_t filled_bytes() const { return filled_bytes_; }
  // Room for at least `min_bytes` (clamped to what is still missing) after
  // the filled part. When it has to grow, the storage at least doubles and
  // reaches at least `size_hint` bytes (both clamped to the total). Returns
  // the start of the writable region; its size is available().
  char* Reserve(int64_t min_bytes, int64_t size_hint = 0);
  int64_t available() const { return size_bytes_ - filled_bytes_; }
  void Commit(int64_t bytes) { filled_bytes_ += bytes; }
  // Converts samples stored in the given byte order to the host's.
  void FromByteOrder(bool big_endian);
  // The samples; call when filled_bytes() == total_bytes().
  Samples Take() { return std::move(samples_); }

 private:
  Samples samples_;
  int64_t total_bytes_;
  int64_t filled_bytes_ = 0;
  int64_t size_bytes_ = 0;
};

// Reads exactly `bytes` bytes at the file's current position into `buffer`
// (which must have room), reporting progress. DataLoss "truncated: expected N
// bytes of samples, got M" when the file ends first.
absl::Status ReadSampleBytes(InputFile& file, int64_t bytes, SampleBuffer& buffer, ReadProgress& progress);

// DataLoss "PATH: truncated: expected N bytes of samples, got M".
absl::Status TruncatedError(const InputFile& file, int64_t expected, int64_t got);

// Inflates one gzip (or zlib) stream from the file's position: drops the
// first `skip` bytes, appends the next `bytes` to `buffer` and requires the
// stream to end there. Several concatenated gzip members are fine; bytes
// after the member that completes the samples are ignored. The buffer grows
// with the data that really arrive (as the compression ratio so far
// predicts), never to what a header merely claims.
absl::Status InflateSamples(InputFile& file, int64_t skip, int64_t bytes, SampleBuffer& buffer, ReadProgress& progress);

// A Grid<3> or Grid<4> from per-axis sizes (3 or 4 of them). Empty spacing
// or origin means unit spacing or zero origin.
absl::StatusOr<Volume> MakeVolume(std::span<const int64_t> dims, Samples samples, std::span<const double> spacing,
                                  std::span<const double> origin);

// Calls `sink(bytes, n)` on consecutive chunks holding the samples in
// little-endian byte order (no copy on little-endian hosts).
absl::Status ForEachLittleEndianChunk(const Samples& samples,
                                      const std::function<absl::Status(const char*, size_t)>& sink);

// Shortest text that reads back as the same double ("nan" for NaN).
std::string FormatDouble(double value);

}  // namespace io_internal
}  // namespace ariso
