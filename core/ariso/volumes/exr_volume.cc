#include "ariso/volumes/exr_volume.h"

#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <climits>
#include <cstring>
#include <exception>
#include <new>
#include <string_view>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

using io_internal::WithPath;

constexpr int kBandRows = 256;  // a multiple of every EXR compression's chunk height
constexpr char kDims[] = "ariso.dims";
constexpr char kSpacing[] = "ariso.spacing";
constexpr char kOrigin[] = "ariso.origin";

// The numbers of a string attribute of part 0; empty when it is absent.
template <class T>
absl::StatusOr<std::vector<T>> NumbersAttribute(const Imf::Header& header, const char* name) {
  std::vector<T> out;
  if (header.find(name) == header.end()) return out;
  const auto* attribute = header.findTypedAttribute<Imf::StringAttribute>(name);
  if (attribute == nullptr) return absl::InvalidArgumentError(absl::StrCat("attribute ", name, " must be a string"));
  for (absl::string_view token : absl::StrSplit(attribute->value(), absl::ByAnyChar(" \t"), absl::SkipEmpty())) {
    T v{};
    const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
    if (r.ec != std::errc() || r.ptr != token.data() + token.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat("attribute ", name, " = ", io_internal::Quote(attribute->value()), " holds a non-number"));
    }
    out.push_back(v);
  }
  return out;
}

absl::StatusOr<Volume> ReadParts(Imf::MultiPartInputFile& in, const ReadOptions& options) {
  const int parts = in.parts();
  const Imf::Header& first = in.header(0);
  const Imath::Box2i window0 = first.dataWindow();
  ARISO_ASSIGN_OR_RETURN(std::vector<int64_t> dims, NumbersAttribute<int64_t>(first, kDims));
  if (dims.empty()) {
    dims = {int64_t{window0.max.x} - window0.min.x + 1, int64_t{window0.max.y} - window0.min.y + 1, parts};
  }
  if (dims.size() != 3 && dims.size() != 4) {
    return absl::InvalidArgumentError(absl::StrCat(kDims, " has ", dims.size(), " numbers; expected nx ny nz [nt]"));
  }
  ARISO_ASSIGN_OR_RETURN(const int64_t bytes,
                         io_internal::CheckedSampleBytes(dims, ScalarType::kFloat32, options.max_bytes));
  const int64_t slices = dims[2] * (dims.size() == 4 ? dims[3] : 1);
  if (slices != parts) {
    return absl::InvalidArgumentError(absl::StrCat(kDims, " = ", absl::StrJoin(dims, " "), " needs ", slices,
                                                   " parts (one per slice) but the file has ", parts));
  }
  ARISO_ASSIGN_OR_RETURN(const std::vector<double> spacing, NumbersAttribute<double>(first, kSpacing));
  ARISO_ASSIGN_OR_RETURN(const std::vector<double> origin, NumbersAttribute<double>(first, kOrigin));
  for (const auto* v : {&spacing, &origin}) {
    if (!v->empty() && v->size() != dims.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat(v == &spacing ? kSpacing : kOrigin, " has ", v->size(), " numbers for ", dims.size(), " axes"));
    }
  }
  std::vector<std::string> channels(parts);
  for (int p = 0; p < parts; ++p) {
    const Imf::Header& h = in.header(p);
    if (h.hasType() && Imf::isDeepData(h.type())) {
      return absl::InvalidArgumentError(absl::StrCat("part ", p, " holds deep data, not a volume slice"));
    }
    const Imath::Box2i w = h.dataWindow();
    const int64_t width = int64_t{w.max.x} - w.min.x + 1, height = int64_t{w.max.y} - w.min.y + 1;
    if (width != dims[0] || height != dims[1]) {
      return absl::InvalidArgumentError(
          absl::StrCat("part ", p, " is ", width, "x", height, " but the slices are ", dims[0], "x", dims[1]));
    }
    std::vector<std::string> names;
    for (auto c = h.channels().begin(); c != h.channels().end(); ++c) {
      if (c.channel().type != Imf::FLOAT && c.channel().type != Imf::HALF) {
        return absl::InvalidArgumentError(absl::StrCat("part ", p, " channel '", c.name(), "' is not FLOAT or HALF"));
      }
      if (c.channel().xSampling != 1 || c.channel().ySampling != 1) {
        return absl::InvalidArgumentError(absl::StrCat("part ", p, " channel '", c.name(), "' is subsampled"));
      }
      names.emplace_back(c.name());
    }
    if (names.size() != 1) {
      return absl::InvalidArgumentError(absl::StrCat("part ", p, " has ", names.size(), " channels (",
                                                     absl::StrJoin(names, ", "), "); a volume slice has exactly one"));
    }
    channels[p] = names[0];
  }

  io_internal::SampleBuffer buffer(ScalarType::kFloat32, bytes);
  io_internal::ReadProgress progress(options.monitor, bytes);
  const int nx = static_cast<int>(dims[0]), ny = static_cast<int>(dims[1]);
  const size_t row_bytes = sizeof(float) * static_cast<size_t>(nx);
  for (int p = 0; p < parts; ++p) {
    Imf::InputPart part(in, p);
    const Imath::Box2i w = in.header(p).dataWindow();
    for (int y0 = 0; y0 < ny; y0 += kBandRows) {
      const int rows = std::min(kBandRows, ny - y0);
      char* dst = buffer.Reserve(static_cast<int64_t>(row_bytes) * rows);
      Imf::FrameBuffer frame;
      frame.insert(channels[p], Imf::Slice::Make(Imf::FLOAT, dst, Imath::V2i(w.min.x, w.min.y + y0), nx, rows,
                                                 sizeof(float), row_bytes));
      part.setFrameBuffer(frame);
      part.readPixels(w.min.y + y0, w.min.y + y0 + rows - 1);
      buffer.Commit(static_cast<int64_t>(row_bytes) * rows);
      ARISO_RETURN_IF_ERROR(progress.Update(buffer.filled_bytes()));
    }
  }
  return io_internal::MakeVolume(dims, buffer.Take(), spacing, origin);
}

std::string Padded(int64_t value) {
  std::string s = std::to_string(value);
  if (s.size() < 4) s.insert(0, 4 - s.size(), '0');
  return s;
}

std::string JoinNumbers(const double* values, int count) {
  std::vector<std::string> parts;
  for (int i = 0; i < count; ++i) parts.push_back(io_internal::FormatDouble(values[i]));
  return absl::StrJoin(parts, " ");
}

// The size in bytes of a value of each OpenEXR 3.1 attribute type that
// OpenEXR reads with a fixed layout, whatever size the file gives it.
// clang-format off
constexpr std::pair<std::string_view, int32_t> kFixedSizes[] = {
    {"box2i", 16},  {"box2f", 16},  {"chromaticities", 32}, {"compression", 1}, {"deepImageState", 1},
    {"double", 8},  {"envmap", 1},  {"float", 4},           {"int", 4},         {"keycode", 28},
    {"lineOrder", 1}, {"m33f", 36}, {"m33d", 72},           {"m44f", 64},       {"m44d", 128},
    {"rational", 8}, {"tiledesc", 9}, {"timecode", 8},      {"v2i", 8},         {"v2f", 8},
    {"v2d", 16},    {"v3i", 12},    {"v3f", 12},            {"v3d", 24},
};
// clang-format on

int32_t LittleInt32(std::string_view bytes, size_t at) {
  int32_t v = 0;
  std::memcpy(&v, bytes.data() + at, 4);  // little-endian, as the machines we run on
  return v;
}

// Whether OpenEXR's reader of an attribute of `type` reads exactly `value`
// (the `size` bytes the file gives it). Most types are read by their own
// layout, not by the size: a size that disagrees would make OpenEXR read
// its next attributes from other bytes than our walk, and allocate what
// those claim.
bool ValueMatchesType(std::string_view type, std::string_view value, size_t longest) {
  for (const auto& [name, size] : kFixedSizes) {
    if (type == name) return value.size() == static_cast<size_t>(size);
  }
  if (type == "chlist") {  // {name, int type, uchar linear, 3 reserved, int xs, int ys}..., "\0"
    size_t at = 0;
    while (at < value.size() && value[at] != '\0') {
      const size_t end = value.find('\0', at);
      if (end == std::string_view::npos || end - at > longest) return false;
      at = end + 1 + 16;
    }
    return at + 1 == value.size();
  }
  if (type == "stringvector") {  // {int length, length bytes}... up to the size
    size_t at = 0;
    while (at < value.size()) {
      if (at + 4 > value.size()) return false;
      const int32_t length = LittleInt32(value, at);
      if (length < 0 || static_cast<size_t>(length) > value.size() - at - 4) return false;
      at += 4 + static_cast<size_t>(length);
    }
    return true;
  }
  if (type == "preview") {  // uint width, uint height, width x height RGBA bytes
    if (value.size() < 8) return false;
    uint32_t wh[2];
    std::memcpy(wh, value.data(), 8);
    const uint64_t pixels = uint64_t{wh[0]} * wh[1];
    return pixels <= value.size() && 4 * pixels == value.size() - 8;
  }
  if (type == "floatvector") return value.size() % 4 == 0;
  return true;  // string, or a type OpenEXR keeps as opaque bytes: read by the size
}

// OpenEXR allocates what a header's attribute claims before it finds the
// file too short (a fuzzed 4 KB file whose string attribute claimed 1.9 GB
// made it take 1.9 GB), so the headers are walked here first: every
// attribute must fit in the file, and be the size that OpenEXR reads for
// its type (a channel list whose size cut its last entry made OpenEXR read
// on and allocate 1.7 GB). The headers are at the start; at most the first
// 16 MiB are read.
absl::Status CheckHeaders(io_internal::InputFile& file) {
  std::string head(static_cast<size_t>(std::min<int64_t>(file.size(), int64_t{16} << 20)), '\0');
  ARISO_ASSIGN_OR_RETURN(const int64_t got, file.Read(head.data(), static_cast<int64_t>(head.size())));
  head.resize(static_cast<size_t>(got));
  if (head.size() < 8 || head.compare(0, 4, "\x76\x2f\x31\x01") != 0) {
    return absl::InvalidArgumentError("not an OpenEXR file (no EXR magic number)");
  }
  const bool multipart = (static_cast<unsigned char>(head[5]) & 0x10) != 0;
  // OpenEXR reads names of at most 31 characters (255 with the long-names
  // flag) and would read a longer one's rest as its type and size.
  const size_t longest = (static_cast<unsigned char>(head[5]) & 0x04) != 0 ? 255 : 31;
  size_t at = 8;
  // A null-terminated string at `at` (false when the window ends first).
  const auto text = [&](std::string& out) {
    const size_t end = head.find('\0', at);
    if (end == std::string::npos) return false;
    out = head.substr(at, end - at);
    at = end + 1;
    return true;
  };
  for (int part = 0;; ++part) {
    if (multipart && part > 0 && at < head.size() && head[at] == '\0')
      return absl::OkStatus();  // the end of the headers
    for (std::string name, type;;) {
      if (!text(name)) return absl::OkStatus();  // beyond the window: OpenEXR checks the rest
      if (name.empty()) break;                   // the end of this header
      if (!text(type) || at + 4 > head.size()) return absl::OkStatus();
      if (name.size() > longest || type.size() > longest) {
        return absl::InvalidArgumentError(
            absl::StrCat("corrupt OpenEXR header: an attribute name or type longer than ", longest, " characters"));
      }
      const int32_t size = LittleInt32(head, at);
      at += 4;
      if (size < 0 || static_cast<int64_t>(at) + size > file.size()) {
        return absl::InvalidArgumentError(absl::StrCat("corrupt OpenEXR header: attribute '", name, "' claims ", size,
                                                       " bytes, more than the file holds"));
      }
      if (at + static_cast<size_t>(size) > head.size()) return absl::OkStatus();  // beyond the window
      // OpenEXR 3.1 releases read an idmanifest as 8 + (size - 4) bytes or
      // as size bytes, so no walk can follow them all.
      if (type == "idmanifest") {
        return absl::InvalidArgumentError(
            absl::StrCat("OpenEXR attribute '", name, "' of type idmanifest is not supported (volumes do not use it)"));
      }
      if (!ValueMatchesType(type, std::string_view(head).substr(at, static_cast<size_t>(size)), longest)) {
        return absl::InvalidArgumentError(absl::StrCat("corrupt OpenEXR header: attribute '", name, "' of type ", type,
                                                       " is not the ", size, " bytes its size says"));
      }
      // Each chunk has an 8-byte offset in the file: OpenEXR sizes its
      // offset table by this count.
      if (name == "chunkCount" && type == "int") {
        const int32_t chunks = LittleInt32(head, at);
        if (chunks < 0 || int64_t{8} * chunks > file.size()) {
          return absl::InvalidArgumentError(
              absl::StrCat("corrupt OpenEXR header: ", chunks, " chunks do not fit in the file"));
        }
      }
      at += static_cast<size_t>(size);
    }
    if (!multipart) return absl::OkStatus();
  }
}

}  // namespace

absl::StatusOr<Volume> ReadExrVolume(const std::string& path, const ReadOptions& options) {
  {
    ARISO_ASSIGN_OR_RETURN(io_internal::InputFile probe, io_internal::InputFile::Open(path));
    if (absl::Status s = CheckHeaders(probe); !s.ok())
      return absl::InvalidArgumentError(absl::StrCat(path, ": ", s.message()));
  }
  try {
    // Nor may a part claim any image size (offset tables, line buffers). No
    // part of a volume is wider or higher than this (each is one nx x ny
    // slice).
    Imf::Header::setMaxImageSize(kMaxExrSide, kMaxExrSide);
    Imf::Header::setMaxTileSize(kMaxExrSide, kMaxExrSide);
    Imf::MultiPartInputFile in(path.c_str());
    auto volume = ReadParts(in, options);
    if (!volume.ok()) return WithPath(path, volume.status());
    return volume;
  } catch (const std::bad_alloc&) {
    return absl::ResourceExhaustedError(absl::StrCat(path, ": out of memory reading the OpenEXR file"));
  } catch (const std::exception& e) {
    return absl::DataLossError(absl::StrCat(path, ": corrupt or unreadable OpenEXR file: ", e.what()));
  } catch (...) {
    return absl::DataLossError(absl::StrCat(path, ": corrupt or unreadable OpenEXR file"));
  }
}

template <int D>
absl::Status WriteExrVolume(const Grid<D>& grid, const std::string& path, bool half) {
  const int64_t nx = grid.dims[0], ny = grid.dims[1], nz = grid.dims[2];
  const int64_t nt = D == 4 ? grid.dims[D - 1] : 1;
  if (nx > INT_MAX || ny > INT_MAX || nz * nt > INT_MAX) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", absl::StrJoin(grid.dims, "x"),
                                                   " is too large for OpenEXR (at most 2^31-1 per side and parts)"));
  }
  {
    // Reports a missing folder or missing permission the same way as the
    // other writers.
    ARISO_ASSIGN_OR_RETURN(io_internal::OutputFile probe, io_internal::OutputFile::Open(path));
    ARISO_RETURN_IF_ERROR(probe.Close());
  }
  const Imf::PixelType type = half ? Imf::HALF : Imf::FLOAT;
  std::vector<Imf::Header> headers;
  for (int64_t t = 0; t < nt; ++t) {
    for (int64_t z = 0; z < nz; ++z) {
      Imf::Header h(static_cast<int>(nx), static_cast<int>(ny));
      h.setName(D == 4 ? absl::StrCat("t", Padded(t), "_z", Padded(z)) : absl::StrCat("z", Padded(z)));
      h.setType(Imf::SCANLINEIMAGE);
      h.compression() = Imf::ZIP_COMPRESSION;
      h.channels().insert("Y", Imf::Channel(type));
      headers.push_back(std::move(h));
    }
  }
  headers[0].insert(kDims, Imf::StringAttribute(absl::StrJoin(grid.dims, " ")));
  headers[0].insert(kSpacing, Imf::StringAttribute(JoinNumbers(grid.spacing.data(), D)));
  headers[0].insert(kOrigin, Imf::StringAttribute(JoinNumbers(grid.origin.data(), D)));
  const auto slice = static_cast<size_t>(nx * ny);
  std::vector<float> floats(slice);
  std::vector<Imath::half> halves(half ? slice : 0);
  try {
    Imf::MultiPartOutputFile out(path.c_str(), headers.data(), static_cast<int>(headers.size()));
    for (int p = 0; p < static_cast<int>(headers.size()); ++p) {
      grid.Visit([&](const auto& v) {
        const size_t start = static_cast<size_t>(p) * slice;
        for (size_t i = 0; i < slice; ++i) floats[i] = static_cast<float>(v[start + i]);
      });
      if (half) std::copy(floats.begin(), floats.end(), halves.begin());
      char* base = half ? reinterpret_cast<char*>(halves.data()) : reinterpret_cast<char*>(floats.data());
      const size_t elem = half ? sizeof(Imath::half) : sizeof(float);
      Imf::FrameBuffer frame;
      frame.insert("Y", Imf::Slice(type, base, elem, elem * static_cast<size_t>(nx)));
      Imf::OutputPart part(out, p);
      part.setFrameBuffer(frame);
      part.writePixels(static_cast<int>(ny));
    }
  } catch (const std::exception& e) {
    return absl::UnknownError(absl::StrCat(path, ": cannot write OpenEXR file: ", e.what()));
  }
  return absl::OkStatus();
}

template absl::Status WriteExrVolume<3>(const Grid<3>&, const std::string&, bool);
template absl::Status WriteExrVolume<4>(const Grid<4>&, const std::string&, bool);

absl::Status WriteExrVolume(const Volume& volume, const std::string& path, bool half) {
  return std::visit([&](const auto& grid) { return WriteExrVolume(grid, path, half); }, volume);
}

}  // namespace ariso
