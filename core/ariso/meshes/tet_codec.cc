#include "ariso/meshes/tet_codec.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "absl/functional/function_ref.h"
#include "absl/strings/str_cat.h"
#include "ariso/base/mesh_world.h"
#include "ariso/base/status_macros.h"
#include "ariso/meshes/validate_mesh.h"
#include "ariso/volumes/file_bytes.h"
#include "ariso/volumes/io_common.h"

namespace ariso {
namespace {

static_assert(std::endian::native == std::endian::little, "the .tet header is written in native order");

constexpr char kMagic[8] = {'A', 'R', 'I', 'S', 'O', 'T', 'E', 'T'};
constexpr uint32_t kVersion = 1;

// The fixed header of docs/tet-format.md, 192 bytes.
struct Header {
  char magic[8];
  uint32_t version;
  uint32_t position_bits;
  uint64_t vertices;
  uint64_t tetrahedra;
  int64_t grid_dims[4];
  double spacing[4];
  double origin[4];
  double lo[4];          // index units
  int32_t step_log2[4];  // quantization step 2^e per axis
  uint64_t raw_bytes;    // the inflated stream
  uint64_t deflated_bytes;
};
static_assert(sizeof(Header) == 192);

uint64_t ZigZag(int64_t v) { return (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63); }
int64_t UnZigZag(uint64_t v) { return static_cast<int64_t>(v >> 1) ^ -static_cast<int64_t>(v & 1); }

void AppendVarint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<char>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<char>(v));
}

// Reads varints from the inflated stream; sets `bad` instead of reading past
// the end or past 35 bits (no value of the format needs more).
struct VarintReader {
  const unsigned char* p;
  const unsigned char* end;
  bool bad = false;
  uint64_t Next() {
    uint64_t v = 0;
    for (int shift = 0; shift < 35; shift += 7) {
      if (p == end) break;
      const unsigned char byte = *p++;
      v |= static_cast<uint64_t>(byte & 0x7F) << shift;
      if ((byte & 0x80) == 0) return v;
    }
    bad = true;
    return 0;
  }
};

absl::Status Corrupt(std::string_view what) {
  return absl::DataLossError(absl::StrCat("corrupt .tet data: ", std::string(what)));
}

// Deflates what is put into it (level 6, as compress2), handing the output
// to `sink` a buffer at a time: the bytes do not depend on how the input is
// split.
class Deflater {
 public:
  explicit Deflater(absl::FunctionRef<absl::Status(std::string_view)> sink) : sink_(sink) {
    ok_ = deflateInit(&z_, 6) == Z_OK;
  }
  ~Deflater() { deflateEnd(&z_); }

  void PutVarint(uint64_t v) {
    AppendVarint(raw_, v);
    if (raw_.size() >= kBuffer) Pump(Z_NO_FLUSH);
  }
  // Finishes the stream; the bytes put in and given out.
  absl::Status Finish() {
    Pump(Z_FINISH);
    return status_;
  }
  uint64_t raw_bytes() const { return raw_bytes_; }
  uint64_t deflated_bytes() const { return deflated_bytes_; }

 private:
  static constexpr size_t kBuffer = size_t{1} << 20;

  void Pump(int flush) {
    if (!ok_ || !status_.ok()) {
      if (status_.ok()) status_ = absl::ResourceExhaustedError("cannot deflate the .tet stream");
      return;
    }
    raw_bytes_ += raw_.size();
    z_.next_in = reinterpret_cast<Bytef*>(raw_.data());
    z_.avail_in = static_cast<uInt>(raw_.size());
    int result = Z_OK;
    do {
      z_.next_out = reinterpret_cast<Bytef*>(out_);
      z_.avail_out = sizeof out_;
      result = deflate(&z_, flush);
      if (result == Z_STREAM_ERROR) {
        status_ = absl::InternalError("cannot deflate the .tet stream");
        return;
      }
      const size_t made = sizeof out_ - z_.avail_out;
      deflated_bytes_ += made;
      if (made > 0) status_ = sink_(std::string_view(out_, made));
    } while (status_.ok() && (z_.avail_out == 0 || (flush == Z_FINISH && result != Z_STREAM_END)));
    raw_.clear();
  }

  absl::FunctionRef<absl::Status(std::string_view)> sink_;
  z_stream z_{};
  bool ok_ = false;
  absl::Status status_;
  std::string raw_;
  char out_[1 << 16];
  uint64_t raw_bytes_ = 0, deflated_bytes_ = 0;
};

// Encodes `mesh` (valid), the deflated stream to `sink`; returns the header.
absl::StatusOr<Header> EncodeTetTo(const MeshChunks<4>& mesh, const TetOptions& options,
                                   absl::FunctionRef<absl::Status(std::string_view)> sink) {
  if (options.position_bits < 4 || options.position_bits > 24) {
    return absl::InvalidArgumentError(absl::StrCat(".tet position bits must be 4..24, got ", options.position_bits));
  }
  if (mesh.vertices > std::numeric_limits<uint32_t>::max()) {
    return absl::ResourceExhaustedError("a .tet mesh holds at most 2^32 - 1 vertices");
  }
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.version = kVersion;
  h.position_bits = static_cast<uint32_t>(options.position_bits);
  h.vertices = mesh.vertices;
  h.tetrahedra = mesh.simplices;
  PositionBox<4> box;
  box.lo.fill(std::numeric_limits<double>::infinity());
  box.hi.fill(-std::numeric_limits<double>::infinity());
  ARISO_RETURN_IF_ERROR(mesh.each_vertices([&](const Mesh<4>& run) {
    const PositionBox<4> b = PositionBounds(run, /*world=*/false);
    for (int a = 0; a < 4; ++a) {
      box.lo[a] = std::min(box.lo[a], b.lo[a]);
      box.hi[a] = std::max(box.hi[a], b.hi[a]);
    }
    return absl::OkStatus();
  }));
  const bool empty = mesh.vertices == 0;
  for (int a = 0; a < 4; ++a) {
    h.grid_dims[a] = mesh.frame.grid_dims[a];
    h.spacing[a] = mesh.frame.spacing[a];
    h.origin[a] = mesh.frame.origin[a];
    const double extent = empty ? 0.0 : box.hi[a] - box.lo[a];
    if (extent > 0) h.step_log2[a] = PowerOfTwoExponentAtLeast(extent / (std::ldexp(1.0, options.position_bits) - 1));
    const double step = std::ldexp(1.0, h.step_log2[a]);
    h.lo[a] = empty ? 0.0 : std::floor(box.lo[a] / step) * step;
  }

  Deflater out(sink);
  int64_t previous[4] = {0, 0, 0, 0};
  ARISO_RETURN_IF_ERROR(mesh.each_vertices([&](const Mesh<4>& run) {
    for (const Point<4>& p : run.positions) {
      for (int a = 0; a < 4; ++a) {
        const int64_t q = std::llround((p[a] - h.lo[a]) / std::ldexp(1.0, h.step_log2[a]));
        out.PutVarint(ZigZag(q - previous[a]));
        previous[a] = q;
      }
    }
    return absl::OkStatus();
  }));
  int64_t first = 0;
  ARISO_RETURN_IF_ERROR(mesh.each_simplices([&](std::span<const Simplex<4>> run) {
    for (const Simplex<4>& t : run) {
      out.PutVarint(ZigZag(static_cast<int64_t>(t[0]) - first));
      first = t[0];
      for (int c = 1; c < 4; ++c) out.PutVarint(ZigZag(static_cast<int64_t>(t[c]) - t[0]));
    }
    return absl::OkStatus();
  }));
  ARISO_RETURN_IF_ERROR(out.Finish());
  h.raw_bytes = out.raw_bytes();
  h.deflated_bytes = out.deflated_bytes();
  return h;
}

}  // namespace

absl::StatusOr<std::string> EncodeTet(const Mesh<4>& mesh, const TetOptions& options) {
  if (auto status = ValidateMesh(mesh); !status.ok()) return status;
  std::string out(sizeof(Header), '\0');
  ARISO_ASSIGN_OR_RETURN(const Header h, EncodeTetTo(ChunksOf(mesh), options, [&](std::string_view bytes) {
                           out.append(bytes);
                           return absl::OkStatus();
                         }));
  std::memcpy(out.data(), &h, sizeof h);
  return out;
}

absl::Status WriteTet(const MeshChunks<4>& mesh, const std::string& path, const TetOptions& options) {
  ARISO_ASSIGN_OR_RETURN(io_internal::OutputFile file, io_internal::OutputFile::Open(path));
  const Header blank{};
  ARISO_RETURN_IF_ERROR(file.Write(&blank, sizeof blank));
  ARISO_ASSIGN_OR_RETURN(const Header h, EncodeTetTo(mesh, options, [&](std::string_view bytes) {
                           return file.Write(bytes.data(), bytes.size());
                         }));
  ARISO_RETURN_IF_ERROR(file.WriteAt(0, &h, sizeof h));
  return file.Close();
}

absl::StatusOr<Mesh<4>> DecodeTet(std::string_view bytes) {
  Header h;
  if (bytes.size() < sizeof h) return Corrupt("shorter than its header");
  std::memcpy(&h, bytes.data(), sizeof h);
  if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) return Corrupt("not a .tet file (bad magic)");
  if (h.version != kVersion) return Corrupt(absl::StrCat("unknown version ", h.version));
  if (h.position_bits < 4 || h.position_bits > 24) return Corrupt("bad position bits");
  if (h.deflated_bytes != bytes.size() - sizeof h) return Corrupt("the deflated size does not match the data");
  // Every varint is 1..5 bytes; zlib inflates at most ~1032x.
  const uint64_t items = 4 * (h.vertices + h.tetrahedra);
  if (h.vertices > std::numeric_limits<uint32_t>::max() || h.tetrahedra > (uint64_t{1} << 40) || h.raw_bytes < items ||
      h.raw_bytes > 5 * items || h.raw_bytes > 1100 * h.deflated_bytes + 64) {
    return Corrupt("counts and sizes disagree");
  }
  for (int a = 0; a < 4; ++a) {
    if (!std::isfinite(h.spacing[a]) || !std::isfinite(h.origin[a]) || !std::isfinite(h.lo[a]) ||
        h.step_log2[a] < -1000 || h.step_log2[a] > 1000 || h.grid_dims[a] < 0) {
      return Corrupt("bad grid or quantization");
    }
  }
  std::string raw(h.raw_bytes, '\0');
  uLongf inflated = static_cast<uLongf>(raw.size());
  if (uncompress(reinterpret_cast<Bytef*>(raw.data()), &inflated,
                 reinterpret_cast<const Bytef*>(bytes.data() + sizeof h),
                 static_cast<uLong>(h.deflated_bytes)) != Z_OK ||
      inflated != raw.size()) {
    return Corrupt("the deflated stream does not inflate to its size");
  }

  Mesh<4> mesh;
  for (int a = 0; a < 4; ++a) {
    mesh.grid_dims[a] = h.grid_dims[a];
    mesh.spacing[a] = h.spacing[a];
    mesh.origin[a] = h.origin[a];
  }
  VarintReader in{reinterpret_cast<const unsigned char*>(raw.data()),
                  reinterpret_cast<const unsigned char*>(raw.data()) + raw.size()};
  mesh.positions.resize(h.vertices);
  int64_t q[4] = {0, 0, 0, 0};
  const int64_t limit = (int64_t{1} << h.position_bits) + 1;
  for (Point<4>& p : mesh.positions) {
    for (int a = 0; a < 4; ++a) {
      q[a] += UnZigZag(in.Next());
      if (q[a] < 0 || q[a] > limit) return Corrupt("position outside its quantization range");
      p[a] = static_cast<float>(h.lo[a] + static_cast<double>(q[a]) * std::ldexp(1.0, h.step_log2[a]));
      if (!std::isfinite(p[a])) return Corrupt("position beyond float range");
    }
  }
  mesh.simplices.resize(h.tetrahedra);
  int64_t first = 0;
  const auto vertices = static_cast<int64_t>(h.vertices);
  for (Simplex<4>& t : mesh.simplices) {
    first += UnZigZag(in.Next());
    if (first < 0 || first >= vertices) return Corrupt("vertex index out of range");
    t[0] = static_cast<uint32_t>(first);
    for (int c = 1; c < 4; ++c) {
      const int64_t v = first + UnZigZag(in.Next());
      if (v < 0 || v >= vertices) return Corrupt("vertex index out of range");
      t[c] = static_cast<uint32_t>(v);
    }
  }
  if (in.bad) return Corrupt("truncated stream");
  if (in.p != in.end) return Corrupt("trailing bytes in the stream");
  return mesh;
}

}  // namespace ariso
