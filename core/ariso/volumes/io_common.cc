#include "ariso/volumes/io_common.h"

#include <sys/stat.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ariso/base/status_macros.h"

namespace ariso::io_internal {
namespace {

constexpr int64_t kChunkBytes = int64_t{4} << 20;
constexpr int64_t kMinGrowthBytes = int64_t{1} << 20;

template <size_t N>
void ReverseEach(char* p, size_t count) {
  for (size_t i = 0; i < count; ++i, p += N) std::reverse(p, p + N);
}

Samples EmptySamples(ScalarType type) {
  return WithScalarType(type, [](auto zero) { return Samples(std::vector<decltype(zero)>()); });
}

}  // namespace

void SwapBytes(char* p, size_t count, size_t size) {
  switch (size) {
    case 2: ReverseEach<2>(p, count); break;
    case 4: ReverseEach<4>(p, count); break;
    case 8: ReverseEach<8>(p, count); break;
    default: break;
  }
}

absl::Status WithPath(const std::string& path, const absl::Status& status) {
  if (status.ok()) return status;
  return absl::Status(status.code(), absl::StrCat(path, ": ", status.message()));
}

absl::Status ErrnoStatus(const std::string& path, std::string_view action, int error) {
  const std::string message = absl::StrCat(path, ": cannot ", std::string(action), ": ", std::strerror(error));
  switch (error) {
    case ENOENT:
    case ENOTDIR: return absl::NotFoundError(message);
    case EACCES:
    case EPERM: return absl::PermissionDeniedError(message);
    case ENOSPC:
    case EDQUOT: return absl::ResourceExhaustedError(message);
    case EISDIR: return absl::InvalidArgumentError(message);
    default: return absl::UnknownError(message);
  }
}

std::string Quote(absl::string_view text) {
  constexpr size_t kMax = 60;
  const bool cut = text.size() > kMax;
  return absl::StrCat("'", absl::CHexEscape(std::string(text.substr(0, kMax))), cut ? "...'" : "'");
}

absl::StatusOr<InputFile> InputFile::Open(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return ErrnoStatus(path, "open", errno);
  InputFile file(path, f, 0);
  struct stat st {};
  if (fstat(fileno(f), &st) != 0) return ErrnoStatus(path, "stat", errno);
  if (!S_ISREG(st.st_mode)) return absl::InvalidArgumentError(absl::StrCat(path, ": is not a regular file"));
  file.size_ = static_cast<int64_t>(st.st_size);
  return file;
}

int64_t InputFile::position() const { return static_cast<int64_t>(ftello(file_.get())); }

absl::Status InputFile::Seek(int64_t offset) {
  if (fseeko(file_.get(), static_cast<off_t>(offset), SEEK_SET) != 0) return ErrnoStatus(path_, "seek", errno);
  return absl::OkStatus();
}

absl::StatusOr<int64_t> InputFile::Read(char* dst, int64_t n) {
  const size_t got = std::fread(dst, 1, static_cast<size_t>(n), file_.get());
  if (got < static_cast<size_t>(n) && std::ferror(file_.get())) return ErrnoStatus(path_, "read", errno);
  return static_cast<int64_t>(got);
}

absl::StatusOr<bool> InputFile::ReadLine(std::string& line, size_t max_length) {
  line.clear();
  int c = 0;
  bool any = false;
  while ((c = std::getc(file_.get())) != EOF) {
    any = true;
    if (c == '\n') break;
    if (line.size() >= max_length) {
      return absl::InvalidArgumentError(
          absl::StrCat(path_, ": header line longer than ", max_length, " bytes (not a text header?)"));
    }
    line.push_back(static_cast<char>(c));
  }
  if (std::ferror(file_.get())) return ErrnoStatus(path_, "read", errno);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return any;
}

absl::StatusOr<OutputFile> OutputFile::Open(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return ErrnoStatus(path, "create", errno);
  return OutputFile(path, f);
}

absl::Status OutputFile::Write(const void* data, size_t n) {
  if (n > 0 && std::fwrite(data, 1, n, file_.get()) != n) return ErrnoStatus(path_, "write", errno);
  return absl::OkStatus();
}

absl::Status OutputFile::WriteAt(int64_t offset, const void* data, size_t n) {
  if (fseeko(file_.get(), static_cast<off_t>(offset), SEEK_SET) != 0) return ErrnoStatus(path_, "seek in", errno);
  ARISO_RETURN_IF_ERROR(Write(data, n));
  if (fseeko(file_.get(), 0, SEEK_END) != 0) return ErrnoStatus(path_, "seek in", errno);
  return absl::OkStatus();
}

absl::Status OutputFile::Close() {
  std::FILE* f = file_.release();
  if (f == nullptr) return absl::OkStatus();
  const bool flushed = std::fflush(f) == 0;
  const int flush_error = errno;
  const bool closed = std::fclose(f) == 0;
  if (!flushed) return ErrnoStatus(path_, "write", flush_error);
  if (!closed) return ErrnoStatus(path_, "close", errno);
  return absl::OkStatus();
}

absl::Status ReadProgress::Update(int64_t done) {
  if (monitor_ == nullptr) return absl::OkStatus();
  if (monitor_->Cancelled()) return absl::CancelledError("reading cancelled");
  const int64_t percent = total_ > 0 ? done * 100 / total_ : 100;
  if (percent != last_reported_) {
    last_reported_ = percent;
    monitor_->Progress("read", total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0);
  }
  return absl::OkStatus();
}

absl::StatusOr<int64_t> CheckedSampleBytes(std::span<const int64_t> dims, ScalarType type, int64_t max_bytes) {
  const std::string sizes = absl::StrJoin(dims, " ");
  for (size_t a = 0; a < dims.size(); ++a) {
    if (dims[a] < 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("size of axis ", a, " is ", dims[a], " (sizes ", sizes, "); sizes must be >= 1"));
    }
  }
  const auto sample_size = static_cast<int64_t>(ScalarSize(type));
  int64_t bytes = sample_size;
  for (int64_t d : dims) {
    if (__builtin_mul_overflow(bytes, d, &bytes)) {
      return absl::InvalidArgumentError(
          absl::StrCat("sizes ", sizes, " of ", std::string(ScalarName(type)), " samples overflow 64-bit byte counts"));
    }
  }
  if (bytes > max_bytes) {
    return absl::InvalidArgumentError(absl::StrCat("sizes ", sizes, " of ", std::string(ScalarName(type)),
                                                   " samples need ", bytes, " bytes, more than the limit of ",
                                                   max_bytes, " bytes (ReadOptions::max_bytes)"));
  }
  return bytes;
}

SampleBuffer::SampleBuffer(ScalarType type, int64_t total_bytes)
    : samples_(EmptySamples(type)), total_bytes_(total_bytes) {}

char* SampleBuffer::Reserve(int64_t min_bytes, int64_t size_hint) {
  const int64_t need = std::min(min_bytes, total_bytes_ - filled_bytes_);
  if (available() < need) {
    int64_t target = std::max({filled_bytes_ + need, size_hint, 2 * size_bytes_, kMinGrowthBytes});
    target = std::min(target, total_bytes_);
    std::visit(
        [&](auto& v) {
          const auto elem = static_cast<int64_t>(sizeof(v[0]));
          const auto count = static_cast<size_t>((target + elem - 1) / elem);
          v.reserve(count);
          v.resize(count);
          size_bytes_ = static_cast<int64_t>(count) * elem;
        },
        samples_);
  }
  return std::visit([&](auto& v) { return reinterpret_cast<char*>(v.data()) + filled_bytes_; }, samples_);
}

void SampleBuffer::FromByteOrder(bool big_endian) {
  if (big_endian == (std::endian::native == std::endian::big)) return;
  std::visit([](auto& v) { SwapBytes(reinterpret_cast<char*>(v.data()), v.size(), sizeof(v[0])); }, samples_);
}

absl::Status ReadSampleBytes(InputFile& file, int64_t bytes, SampleBuffer& buffer, ReadProgress& progress) {
  buffer.Reserve(bytes, buffer.filled_bytes() + bytes);
  int64_t got = 0;
  while (got < bytes) {
    const int64_t want = std::min(kChunkBytes, bytes - got);
    ARISO_ASSIGN_OR_RETURN(const int64_t n, file.Read(buffer.Reserve(want), want));
    buffer.Commit(n);
    got += n;
    if (n < want) {
      return absl::DataLossError(
          absl::StrCat(file.path(), ": truncated: expected ", bytes, " bytes of samples, got ", got));
    }
    ARISO_RETURN_IF_ERROR(progress.Update(buffer.filled_bytes()));
  }
  return absl::OkStatus();
}

namespace {

constexpr size_t kInflateInputBytes = size_t{256} << 10;
constexpr int64_t kInflateMinRoom = int64_t{64} << 10;

}  // namespace

absl::Status TruncatedError(const InputFile& file, int64_t expected, int64_t got) {
  return absl::DataLossError(
      absl::StrCat(file.path(), ": truncated: expected ", expected, " bytes of samples, got ", got));
}

absl::Status InflateSamples(InputFile& file, int64_t skip, int64_t bytes, SampleBuffer& buffer,
                            ReadProgress& progress) {
  const double compressed = static_cast<double>(std::max<int64_t>(1, file.size() - file.position()));
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) return absl::ResourceExhaustedError("cannot initialize zlib");
  struct InflateEnd {
    z_stream* z;
    ~InflateEnd() { inflateEnd(z); }
  } end{&zs};
  std::vector<unsigned char> input(kInflateInputBytes);
  std::array<unsigned char, 16384> scratch{};
  const int64_t start = buffer.filled_bytes();
  int64_t produced = 0, read = 0;
  bool eof = false;
  while (true) {
    if (zs.avail_in == 0 && !eof) {
      ARISO_ASSIGN_OR_RETURN(const int64_t n,
                             file.Read(reinterpret_cast<char*>(input.data()), static_cast<int64_t>(input.size())));
      zs.next_in = input.data();
      zs.avail_in = static_cast<uInt>(n);
      read += n;
      eof = n == 0;
    }
    const bool into_samples = skip == 0 && produced < bytes;
    int64_t room = 0;
    if (into_samples) {
      // Grow towards the size the compression ratio so far predicts: data
      // that really arrives, never what the header merely claims.
      const double consumed = static_cast<double>(std::max<int64_t>(1, read - zs.avail_in));
      const double predicted = static_cast<double>(produced) * compressed / consumed * 1.125;
      const int64_t hint = start + static_cast<int64_t>(std::min(predicted, static_cast<double>(bytes)));
      zs.next_out = reinterpret_cast<unsigned char*>(buffer.Reserve(kInflateMinRoom, hint));
      room = std::min(buffer.available(), bytes - produced);
    } else {
      zs.next_out = scratch.data();
      room = skip > 0 ? std::min<int64_t>(skip, static_cast<int64_t>(scratch.size()))
                      : static_cast<int64_t>(scratch.size());
    }
    const auto room_u = static_cast<uInt>(std::min<int64_t>(room, int64_t{1} << 30));
    zs.avail_out = room_u;
    const int ret = inflate(&zs, Z_NO_FLUSH);
    const int64_t wrote = room_u - zs.avail_out;
    if (into_samples) {
      buffer.Commit(wrote);
      produced += wrote;
      ARISO_RETURN_IF_ERROR(progress.Update(buffer.filled_bytes()));
    } else if (skip > 0) {
      skip -= wrote;
    } else if (wrote > 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(file.path(), ": the gzip data hold more than the ", bytes,
                       " bytes of samples the header declares; check its sizes and sample type"));
    }
    switch (ret) {
      case Z_OK: break;
      case Z_STREAM_END:
        if (skip == 0 && produced == bytes) return absl::OkStatus();
        if (zs.avail_in == 0 && eof) return TruncatedError(file, bytes, produced);
        if (inflateReset(&zs) != Z_OK) return absl::InternalError("zlib inflateReset failed");
        break;
      case Z_BUF_ERROR:
        if (eof && zs.avail_in == 0) {
          if (produced == bytes) {
            return absl::DataLossError(absl::StrCat(file.path(),
                                                    ": truncated: the gzip stream ends before its trailer"
                                                    " (all ",
                                                    bytes, " bytes of samples arrived)"));
          }
          return TruncatedError(file, bytes, produced);
        }
        break;
      case Z_MEM_ERROR: return absl::ResourceExhaustedError(absl::StrCat(file.path(), ": zlib is out of memory"));
      default:
        return absl::DataLossError(absl::StrCat(file.path(), ": corrupt gzip data after ", produced, " of ", bytes,
                                                " bytes of samples: ", zs.msg != nullptr ? zs.msg : "unknown error"));
    }
  }
}

absl::StatusOr<Volume> MakeVolume(std::span<const int64_t> dims, Samples samples, std::span<const double> spacing,
                                  std::span<const double> origin) {
  const size_t d = dims.size();
  if ((d != 3 && d != 4) || (!spacing.empty() && spacing.size() != d) || (!origin.empty() && origin.size() != d)) {
    return absl::InvalidArgumentError(absl::StrCat("a volume needs 3 or 4 axes with as many spacings and origins; got ",
                                                   d, " sizes, ", spacing.size(), " spacings, ", origin.size(),
                                                   " origins"));
  }
  auto build = [&]<int D>() -> absl::StatusOr<Volume> {
    std::array<int64_t, D> dims_a{};
    std::array<double, D> spacing_a = UnitSpacing<D>();
    std::array<double, D> origin_a{};
    std::copy(dims.begin(), dims.end(), dims_a.begin());
    std::copy(spacing.begin(), spacing.end(), spacing_a.begin());
    std::copy(origin.begin(), origin.end(), origin_a.begin());
    ARISO_ASSIGN_OR_RETURN(Grid<D> grid, MakeGrid<D>(dims_a, std::move(samples), spacing_a, origin_a));
    return Volume(std::move(grid));
  };
  if (d == 3) return build.template operator()<3>();
  return build.template operator()<4>();
}

absl::Status ForEachLittleEndianChunk(const Samples& samples,
                                      const std::function<absl::Status(const char*, size_t)>& sink) {
  return std::visit(
      [&](const auto& v) -> absl::Status {
        const size_t elem = sizeof(v[0]);
        const char* bytes = reinterpret_cast<const char*>(v.data());
        const size_t total = v.size() * elem;
        const size_t chunk = static_cast<size_t>(kChunkBytes) / elem * elem;
        for (size_t off = 0; off < total; off += chunk) {
          const size_t n = std::min(chunk, total - off);
          if constexpr (std::endian::native == std::endian::big) {
            std::vector<char> swapped;
            swapped.assign(bytes + off, bytes + off + n);
            SwapBytes(swapped.data(), n / elem, elem);
            ARISO_RETURN_IF_ERROR(sink(swapped.data(), n));
          } else {
            ARISO_RETURN_IF_ERROR(sink(bytes + off, n));
          }
        }
        return absl::OkStatus();
      },
      samples);
}

std::string FormatDouble(double value) {
  if (std::isnan(value)) return "nan";
  std::array<char, 64> buf{};
  const auto result = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return std::string(buf.data(), result.ptr);
}

}  // namespace ariso::io_internal
