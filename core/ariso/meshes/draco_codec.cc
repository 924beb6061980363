#include "ariso/meshes/draco_codec.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>
#include <queue>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/container/flat_hash_set.h"
#include "absl/strings/str_cat.h"
#include "ariso/base/mesh_world.h"
#include "ariso/base/status_macros.h"
#include "ariso/meshes/validate_mesh.h"
#include "ariso/volumes/file_bytes.h"
#include "tbb/parallel_for.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include "draco/compression/config/compression_shared.h"
#include "draco/compression/decode.h"
#include "draco/compression/encode.h"
#include "draco/compression/point_cloud/point_cloud_decoder.h"
#include "draco/mesh/mesh.h"
#pragma GCC diagnostic pop

namespace ariso {
namespace {

absl::Status CheckRange(const char* name, int value, int lo, int hi) {
  if (value >= lo && value <= hi) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat("Draco option ", name, " is ", value, "; it must be in ", lo, "..", hi));
}

int AddFloat3Attribute(draco::Mesh& dm, draco::GeometryAttribute::Type type, size_t n) {
  draco::GeometryAttribute ga;
  ga.Init(type, nullptr, 3, draco::DT_FLOAT32, false, sizeof(float) * 3, 0);
  return dm.AddAttribute(ga, true, static_cast<uint32_t>(n));
}

// Reads a 3-component attribute of every point, or fails on inconsistent data.
absl::Status ReadFloat3(const draco::PointCloud& pc, const draco::PointAttribute& attr, const char* what,
                        std::vector<Point<3>>& out) {
  if (attr.num_components() != 3 || attr.data_type() != draco::DT_FLOAT32 || attr.byte_stride() < 12) {
    return absl::InvalidArgumentError(absl::StrCat("Draco ", what, " attribute is not 3 float32 components"));
  }
  // The floats as decoded, copied (Draco's ConvertValue would read the
  // attribute's `normalized` flag, which a hostile stream sets to a byte
  // that is no bool: undefined behaviour found by fuzz_draco).
  out.resize(pc.num_points());
  for (uint32_t i = 0; i < pc.num_points(); ++i) {
    const draco::AttributeValueIndex vi = attr.mapped_index(draco::PointIndex(i));
    if (vi.value() >= attr.size()) {
      return absl::InvalidArgumentError(absl::StrCat("Draco ", what, " of point ", i, " is unreadable"));
    }
    std::memcpy(out[i].data(), attr.GetAddress(vi), sizeof(Point<3>));
  }
  return absl::OkStatus();
}

// Position quantization on a power-of-two step whose lattice contains the
// grid's vertices when the spacing is a multiple of the step (spacing 1, 0.5,
// 1.5, ...). Isosurface vertices lie on grid edges, so two of their three
// coordinates are grid coordinates: on such a lattice they quantize exactly,
// and Draco's parallelogram prediction hits them (about 5 % fewer bytes on
// embryo). The step is the smallest power of two that covers the mesh's
// extent in 2^bits - 3 steps (room for the rounded-down origin and one step
// of float slack), so the error per axis, half a step, is below
// extent / (2^bits - 3). Draco's own bounding-box quantization (error
// extent / (2^bits - 1) / 2) is used instead below 4 bits, above 23 bits
// (where Draco's float arithmetic no longer resolves single steps), for a
// mesh of one point, and where float rounding would break the bound.
struct Lattice {
  std::array<float, 3> origin{};
  double step = 0;
  int bits = 0;
  float range() const { return static_cast<float>(step * (std::ldexp(1.0, bits) - 1)); }
};
std::optional<Lattice> AlignedLattice(const Mesh<3>& mesh, bool world, int bits) {
  if (bits < 4 || bits > 23) return std::nullopt;
  const auto [lo, hi] = PositionBounds(mesh, world);
  std::array<double, 3> base{};
  if (world) base = mesh.origin;
  const double steps = std::ldexp(1.0, bits) - 1;
  double extent = 0;
  for (int a = 0; a < 3; ++a) extent = std::max(extent, hi[a] - lo[a]);
  if (!(extent > 0) || !std::isfinite(extent)) return std::nullopt;
  Lattice lattice;
  lattice.bits = bits;
  lattice.step = std::ldexp(1.0, PowerOfTwoExponentAtLeast(extent / (steps - 2)));
  const float range = lattice.range();
  if (!std::isnormal(range) || !std::isfinite(range)) return std::nullopt;
  for (int a = 0; a < 3; ++a) {
    // The lattice point at or below the minimum; one step of slack above.
    lattice.origin[a] = static_cast<float>(base[a] + std::floor((lo[a] - base[a]) / lattice.step) * lattice.step);
    if (!(lattice.origin[a] <= lo[a]) || !(lattice.origin[a] + lattice.step * (steps - 1) >= hi[a])) {
      return std::nullopt;
    }
  }
  return lattice;
}

// Quantization can put two points on one lattice point: marching-cubes
// vertices near a sample (edge parameter near 0 or 1) lie closer than a step
// to each other, and a client that welds by position (three.js
// mergeVertices, vtkCleanPolyData) would then join them and pinch the
// surface. So points are snapped to the lattice here, as if in index order:
// one that finds its lattice point taken by an earlier point moves to the
// nearest free one within two steps per axis (nearest to its exact
// position), which keeps every point distinct and the error per axis below
// 2.5 steps. Returns the snapped points.
//
// Only the few points that meet a taken cell need that order. A cell is
// taken before point i exactly when a point k < i has it as its own cell
// (k kept it, or k moved because it was taken already) or moved into it;
// so the least point of each own cell is found in parallel (CellTable), and
// only the points that share their cell with a lesser one, or whose cell a
// lesser one moved into, are visited in index order.
using Cell = std::array<int32_t, 3>;

// Open addressing over point indices, holding the least point of each cell;
// filled in parallel (compare-and-swap on the slots). 8 bytes per point.
class CellTable {
 public:
  static constexpr uint32_t kEmpty = UINT32_MAX;
  explicit CellTable(const std::vector<Cell>& cells) : cells_(cells) {
    size_t size = 2;
    while (size < 2 * cells.size()) size *= 2;
    slots_.assign(size, kEmpty);
    mask_ = size - 1;
    tbb::parallel_for(size_t{0}, cells.size(), [&](size_t i) { Insert(static_cast<uint32_t>(i)); });
  }
  // The least point whose own cell is `c`, or kEmpty.
  uint32_t Least(const Cell& c) const {
    for (size_t p = Hash(c);; p = (p + 1) & mask_) {
      const uint32_t at = slots_[p];
      if (at == kEmpty || cells_[at] == c) return at;
    }
  }

 private:
  size_t Hash(const Cell& c) const {
    uint64_t h = static_cast<uint32_t>(c[0]) * 0x9E3779B97F4A7C15ULL ^
                 static_cast<uint32_t>(c[1]) * 0xC2B2AE3D27D4EB4FULL ^
                 static_cast<uint32_t>(c[2]) * 0x165667B19E3779F9ULL;
    h ^= h >> 29;
    return static_cast<size_t>(h * 0xBF58476D1CE4E5B9ULL >> 20) & mask_;
  }
  void Insert(uint32_t i) {
    for (size_t p = Hash(cells_[i]);; p = (p + 1) & mask_) {
      std::atomic_ref<uint32_t> slot(slots_[p]);
      uint32_t at = slot.load(std::memory_order_relaxed);
      while (at == kEmpty) {
        if (slot.compare_exchange_weak(at, i, std::memory_order_relaxed)) return;
      }
      if (cells_[at] != cells_[i]) continue;
      // A slot, once filled, only ever holds points of its cell.
      while (i < at && !slot.compare_exchange_weak(at, i, std::memory_order_relaxed)) {
      }
      return;
    }
  }
  const std::vector<Cell>& cells_;
  std::vector<uint32_t> slots_;
  size_t mask_ = 0;
};

std::vector<Point<3>> SnapApart(const std::vector<Point<3>>& points, const Lattice& lattice, DracoReport& report) {
  const int32_t top = (int32_t{1} << lattice.bits) - 1;
  const size_t n = points.size();
  const auto exact = [&](size_t i, int a) {
    return (static_cast<double>(points[i][a]) - lattice.origin[a]) / lattice.step;
  };
  std::vector<Cell> cells(n);
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
    for (int a = 0; a < 3; ++a) cells[i][a] = std::clamp(static_cast<int32_t>(std::lround(exact(i, a))), 0, top);
  });
  const CellTable least(cells);
  // The points that share their cell with a lesser one, in index order.
  std::priority_queue<uint32_t, std::vector<uint32_t>, std::greater<>> visit;
  {
    std::vector<uint8_t> shares(n);
    tbb::parallel_for(size_t{0}, n, [&](size_t i) { shares[i] = least.Least(cells[i]) != i; });
    std::vector<uint32_t> later;
    for (size_t i = 0; i < n; ++i) {
      if (shares[i]) later.push_back(static_cast<uint32_t>(i));
    }
    visit = decltype(visit)(std::greater<>(), std::move(later));
  }
  // Offsets within two steps, nearest first (ties in a fixed order).
  std::vector<Cell> offsets;
  for (int32_t z = -2; z <= 2; ++z) {
    for (int32_t y = -2; y <= 2; ++y) {
      for (int32_t x = -2; x <= 2; ++x) {
        if (x != 0 || y != 0 || z != 0) offsets.push_back({x, y, z});
      }
    }
  }
  absl::flat_hash_map<Cell, uint32_t> moved;  // cell -> the point that moved into it
  std::vector<std::pair<double, Cell>> candidates;
  uint32_t last = CellTable::kEmpty;
  while (!visit.empty()) {
    const uint32_t i = visit.top();
    visit.pop();
    if (i == last) continue;  // queued twice
    last = i;
    // Taken before i: some k < i has it as its own cell, or moved into it.
    const auto taken = [&](const Cell& c) {
      const uint32_t k = least.Least(c);
      return (k != CellTable::kEmpty && k < i) || moved.contains(c);
    };
    candidates.clear();
    for (const Cell& o : offsets) {
      Cell c{};
      double d2 = 0;
      bool inside = true;
      for (int a = 0; a < 3; ++a) {
        c[a] = cells[i][a] + o[a];
        inside &= c[a] >= 0 && c[a] <= top;
        d2 += (c[a] - exact(i, a)) * (c[a] - exact(i, a));
      }
      if (inside) candidates.emplace_back(d2, c);
    }
    // Nearest first, ties in offset order: the least of those not tried
    // (a sort would cost the ~124 candidates each time; the first or second
    // is nearly always free).
    bool found = false;
    for (size_t tried = 0; tried < candidates.size() && !found; ++tried) {
      size_t best = 0;
      for (size_t k = 1; k < candidates.size(); ++k) best = candidates[k].first < candidates[best].first ? k : best;
      const Cell c = candidates[best].second;
      candidates[best].first = std::numeric_limits<double>::infinity();
      if (taken(c)) continue;
      moved.emplace(c, i);
      // The point whose own cell this is comes later, and now finds it taken.
      if (const uint32_t k = least.Least(c); k != CellTable::kEmpty) visit.push(k);
      found = true;
    }
    ++(found ? report.separated : report.shared);
  }
  for (const auto& [c, i] : moved) cells[i] = c;
  std::vector<Point<3>> out(n);
  tbb::parallel_for(size_t{0}, n, [&](size_t i) {
    for (int a = 0; a < 3; ++a) {
      out[i][a] = static_cast<float>(lattice.origin[a] + static_cast<double>(cells[i][a]) * lattice.step);
    }
  });
  return out;
}

// Points that share a position under Draco's own quantization (the range of
// the largest side in 2^bits - 1 steps from the bounding box's corner);
// `points` are the mesh's positions, world ones when `world`.
int64_t SharedUnderDracoQuantization(const Mesh<3>& mesh, bool world, const std::vector<Point<3>>& points, int bits) {
  const auto [lo, hi] = PositionBounds(mesh, world);
  double range = 0;
  for (int a = 0; a < 3; ++a) range = std::max(range, hi[a] - lo[a]);
  if (!(range > 0)) return points.empty() ? 0 : static_cast<int64_t>(points.size()) - 1;
  const double scale = (std::ldexp(1.0, bits) - 1) / range;
  absl::flat_hash_set<std::array<int64_t, 3>> seen;
  int64_t shared = 0;
  for (const Point<3>& p : points) {
    std::array<int64_t, 3> q{};
    for (int a = 0; a < 3; ++a) q[a] = static_cast<int64_t>(std::floor((p[a] - lo[a]) * scale + 0.5));
    shared += !seen.insert(q).second;
  }
  return shared;
}

}  // namespace

absl::Status ValidateDracoOptions(const DracoOptions& options) {
  ARISO_RETURN_IF_ERROR(CheckRange("position_bits", options.position_bits, 1, 30));
  ARISO_RETURN_IF_ERROR(CheckRange("normal_bits", options.normal_bits, 1, 30));
  ARISO_RETURN_IF_ERROR(CheckRange("speed", options.speed, 0, 10));
  return CheckRange("parts", options.parts, 1, kMaxDracoParts);
}

namespace {

// The triangles of up to `parts` slabs across the longest axis of `points`'
// box, of about equal triangle counts (by the centroid's coordinate), each
// in mesh order; none empty.
std::vector<std::vector<uint32_t>> Slabs(const Mesh<3>& mesh, const std::vector<Point<3>>& points, size_t parts) {
  std::array<float, 3> lo, hi;
  lo.fill(std::numeric_limits<float>::infinity());
  hi.fill(-std::numeric_limits<float>::infinity());
  for (const Point<3>& p : points) {
    for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  }
  int axis = 0;
  for (int a = 1; a < 3; ++a) axis = hi[a] - lo[a] > hi[axis] - lo[axis] ? a : axis;
  std::vector<float> key(mesh.simplices.size());
  for (size_t f = 0; f < key.size(); ++f) {
    const Simplex<3>& t = mesh.simplices[f];
    key[f] = points[t[0]][axis] + points[t[1]][axis] + points[t[2]][axis];
  }
  std::vector<float> sorted = key;
  std::vector<float> cuts;
  for (size_t k = 1; k < parts; ++k) {
    const auto at = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() * k / parts);
    std::nth_element(sorted.begin(), at, sorted.end());
    cuts.push_back(*at);
  }
  std::vector<std::vector<uint32_t>> slabs(parts);
  for (size_t f = 0; f < key.size(); ++f) {
    slabs[static_cast<size_t>(std::upper_bound(cuts.begin(), cuts.end(), key[f]) - cuts.begin())].push_back(
        static_cast<uint32_t>(f));
  }
  std::erase_if(slabs, [](const auto& slab) { return slab.empty(); });  // ties at a cut
  return slabs;
}

// One Draco stream of the triangles `part` (all when null) at the positions
// `points` (normals from the mesh when asked), quantized as `quantize` sets
// up the encoder. The whole mesh's stream holds every point in mesh order; a
// part's, the points its triangles use in first-use order.
absl::StatusOr<std::string> EncodeStream(const Mesh<3>& mesh, const std::vector<Point<3>>& points,
                                         const std::vector<uint32_t>* part, const DracoOptions& options, bool world,
                                         const std::function<void(draco::Encoder&)>& quantize) {
  const bool whole = part == nullptr;
  const size_t faces = whole ? mesh.simplices.size() : part->size();
  const auto face = [&](size_t f) -> const Simplex<3>& { return mesh.simplices[whole ? f : (*part)[f]]; };
  std::vector<uint32_t> local;  // mesh point -> the stream's point
  std::vector<uint32_t> used;
  if (whole) {
    used.resize(points.size());
    std::iota(used.begin(), used.end(), 0U);
  } else {
    local.assign(points.size(), UINT32_MAX);
    for (size_t f = 0; f < faces; ++f) {
      for (const uint32_t v : face(f)) {
        if (local[v] == UINT32_MAX) {
          local[v] = static_cast<uint32_t>(used.size());
          used.push_back(v);
        }
      }
    }
  }
  const size_t n = used.size();
  draco::Mesh dm;
  dm.set_num_points(static_cast<uint32_t>(n));
  draco::PointAttribute* pos = dm.attribute(AddFloat3Attribute(dm, draco::GeometryAttribute::POSITION, n));
  for (size_t i = 0; i < n; ++i)
    pos->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), points[used[i]].data());
  const bool normals = options.normals && !mesh.normals.empty();
  if (normals) {
    draco::PointAttribute* nrm = dm.attribute(AddFloat3Attribute(dm, draco::GeometryAttribute::NORMAL, n));
    for (size_t i = 0; i < n; ++i) {
      const Point<3>& m = mesh.normals[used[i]];
      const Point<3> v = world ? NormalToWorld(mesh, m) : m;
      nrm->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), v.data());
    }
  }
  dm.SetNumFaces(faces);
  const auto id = [&](uint32_t v) { return draco::PointIndex(whole ? v : local[v]); };
  for (size_t f = 0; f < faces; ++f) {
    const Simplex<3>& t = face(f);
    dm.SetFace(draco::FaceIndex(static_cast<uint32_t>(f)), {id(t[0]), id(t[1]), id(t[2])});
  }

  draco::Encoder encoder;
  quantize(encoder);
  if (normals) encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, options.normal_bits);
  encoder.SetSpeedOptions(options.speed, options.speed);
  draco::EncoderBuffer buffer;
  const draco::Status st = encoder.EncodeMeshToBuffer(dm, &buffer);
  if (!st.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("Draco cannot encode this mesh (", n, " points, ", faces, " triangles): ", st.error_msg_string()));
  }
  return std::string(buffer.data(), buffer.size());
}

}  // namespace

absl::StatusOr<DracoParts> EncodeDracoParts(const Mesh<3>& mesh, const DracoOptions& options, bool world,
                                            DracoReport* report) {
  DracoReport unused;
  DracoReport& r = report != nullptr ? *report : unused;
  r = {};
  ARISO_RETURN_IF_ERROR(ValidateDracoOptions(options));
  ARISO_RETURN_IF_ERROR(ValidateMesh(mesh));
  DracoParts out;
  if (mesh.simplices.empty()) return out;
  if (mesh.positions.size() > UINT32_MAX) {
    return absl::InvalidArgumentError(
        absl::StrCat("Draco cannot hold ", mesh.positions.size(), " points (at most 2^32 - 1)"));
  }

  const size_t n = mesh.positions.size();
  std::vector<Point<3>> points(n);
  for (size_t i = 0; i < n; ++i) points[i] = world ? ToWorld(mesh, mesh.positions[i]) : mesh.positions[i];
  std::function<void(draco::Encoder&)> quantize;
  size_t parts = 1;
  if (const std::optional<Lattice> lattice = AlignedLattice(mesh, world, options.position_bits)) {
    points = SnapApart(points, *lattice, r);
    quantize = [lattice = *lattice](draco::Encoder& e) {
      e.SetAttributeExplicitQuantization(draco::GeometryAttribute::POSITION, lattice.bits, 3, lattice.origin.data(),
                                         lattice.range());
    };
    // Only on the shared lattice do seam points decode alike in every part.
    parts = std::clamp<size_t>(mesh.simplices.size() / kMinPartTriangles, 1, static_cast<size_t>(options.parts));
  } else {
    r.shared = SharedUnderDracoQuantization(mesh, world, points, options.position_bits);
    quantize = [bits = options.position_bits](draco::Encoder& e) {
      e.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
    };
  }
  std::vector<std::vector<uint32_t>> slabs;
  if (parts > 1) {
    slabs = Slabs(mesh, points, parts);
    parts = slabs.size();
  }
  std::vector<absl::StatusOr<std::string>> streams(parts);
  tbb::parallel_for(size_t{0}, parts, [&](size_t k) {
    streams[k] = EncodeStream(mesh, points, parts > 1 ? &slabs[k] : nullptr, options, world, quantize);
  });
  for (auto& stream : streams) {
    if (!stream.ok()) return stream.status();
    out.part_bytes.push_back(stream->size());
    out.bytes += *stream;
  }
  return out;
}

absl::StatusOr<std::string> EncodeDraco(const Mesh<3>& mesh, DracoOptions options, bool world, DracoReport* report) {
  options.parts = 1;
  ARISO_ASSIGN_OR_RETURN(DracoParts encoded, EncodeDracoParts(mesh, options, world, report));
  return std::move(encoded.bytes);
}

namespace {

// Draco 1.5.5's Edgebreaker decoder trusts the counts in the stream: 3 KB
// can make it allocate 10 GB (fuzz_draco). So the connectivity header's
// counts are read first and must fit the stream: at most kMaxFacesPerByte
// faces (and points) per byte. ariso's meshes take ~1.2 bytes per triangle,
// Draco's best a few bits. Only bitstream 2.2 without metadata (what Draco
// 1.4-1.5 and so ariso's servers write) has its header read here.
constexpr uint64_t kMaxFacesPerByte = 1024;

bool ReadVarint(draco::DecoderBuffer& buffer, uint64_t& value) {
  value = 0;
  for (int shift = 0; shift < 35; shift += 7) {
    uint8_t byte = 0;
    if (!buffer.Decode(&byte)) return false;
    value |= static_cast<uint64_t>(byte & 0x7f) << shift;
    if ((byte & 0x80) == 0) return true;
  }
  return false;
}

absl::Status CheckCounts(std::string_view bytes) {
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  draco::DracoHeader header;
  if (!draco::PointCloudDecoder::DecodeHeader(&buffer, &header).ok()) {
    return absl::InvalidArgumentError("not a Draco stream: no Draco header");
  }
  if (header.version_major != draco::kDracoMeshBitstreamVersionMajor ||
      header.version_minor != draco::kDracoMeshBitstreamVersionMinor || (header.flags & METADATA_FLAG_MASK) != 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "a Draco stream of bitstream version ", header.version_major, ".", header.version_minor,
        (header.flags & METADATA_FLAG_MASK) != 0 ? " with metadata" : "", ": ariso reads 2.2 without metadata"));
  }
  uint64_t faces = 0, points = 0;
  bool read = false;
  if (header.encoder_method == draco::MESH_EDGEBREAKER_ENCODING) {
    uint8_t traversal = 0;
    read = buffer.Decode(&traversal) && ReadVarint(buffer, points) && ReadVarint(buffer, faces);
  } else if (header.encoder_method == draco::MESH_SEQUENTIAL_ENCODING) {
    read = ReadVarint(buffer, faces) && ReadVarint(buffer, points);
  }
  if (!read) return absl::InvalidArgumentError("cannot decode the Draco mesh: its connectivity header is cut short");
  const uint64_t most = kMaxFacesPerByte * bytes.size();
  if (faces > most || points > most) {
    return absl::InvalidArgumentError(absl::StrCat("the Draco stream claims ", faces, " faces and ", points,
                                                   " points in ", bytes.size(), " bytes: not a real mesh"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Mesh<3>> DecodeDraco(std::string_view bytes) {
  Mesh<3> mesh;
  if (bytes.empty()) return mesh;
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  const auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("not a Draco stream: ", type.status().error_msg_string()));
  }
  if (type.value() != draco::TRIANGULAR_MESH) {
    return absl::InvalidArgumentError("the Draco stream holds a point cloud, not a triangle mesh");
  }
  ARISO_RETURN_IF_ERROR(CheckCounts(bytes));
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
  if (!decoded.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot decode the Draco mesh: ", decoded.status().error_msg_string()));
  }
  const draco::Mesh& dm = *decoded.value();
  const draco::PointAttribute* pos = dm.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (pos == nullptr) return absl::InvalidArgumentError("the Draco mesh has no POSITION attribute");
  ARISO_RETURN_IF_ERROR(ReadFloat3(dm, *pos, "POSITION", mesh.positions));
  if (const draco::PointAttribute* nrm = dm.GetNamedAttribute(draco::GeometryAttribute::NORMAL)) {
    ARISO_RETURN_IF_ERROR(ReadFloat3(dm, *nrm, "NORMAL", mesh.normals));
  }
  mesh.simplices.resize(dm.num_faces());
  for (uint32_t f = 0; f < dm.num_faces(); ++f) {
    const draco::Mesh::Face& face = dm.face(draco::FaceIndex(f));
    for (int k = 0; k < 3; ++k) {
      if (face[k].value() >= dm.num_points()) {
        return absl::InvalidArgumentError(
            absl::StrCat("Draco face ", f, " refers to point ", face[k].value(), " of ", dm.num_points()));
      }
      mesh.simplices[f][k] = face[k].value();
    }
  }
  return mesh;
}

absl::StatusOr<Mesh<3>> DecodeDracoParts(std::string_view bytes, const std::vector<uint64_t>& part_bytes) {
  if (part_bytes.size() <= 1) return DecodeDraco(bytes);  // one stream (or a server that does not say)
  uint64_t total = 0;
  for (const uint64_t b : part_bytes) {
    if (b == 0 || b > bytes.size() - total) {
      return absl::InvalidArgumentError(
          absl::StrCat("the Draco parts' sizes do not add up to the ", bytes.size(), " bytes received"));
    }
    total += b;
  }
  if (total != bytes.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the Draco parts hold ", total, " bytes of the ", bytes.size(), " received"));
  }
  // Points at one position are one point: a seam's, or one Draco split
  // where a part's triangles around it do not form one fan.
  Mesh<3> out;
  absl::flat_hash_map<Point<3>, uint32_t> welded;
  uint64_t at = 0;
  for (size_t k = 0; k < part_bytes.size(); at += part_bytes[k++]) {
    ARISO_ASSIGN_OR_RETURN(const Mesh<3> part, DecodeDraco(bytes.substr(at, part_bytes[k])));
    if (k > 0 && part.normals.empty() != out.normals.empty()) {
      return absl::InvalidArgumentError("some Draco parts have normals and some do not");
    }
    std::vector<uint32_t> id(part.positions.size());
    for (size_t i = 0; i < part.positions.size(); ++i) {
      const auto [it, fresh] = welded.try_emplace(part.positions[i], static_cast<uint32_t>(out.positions.size()));
      if (fresh) {
        out.positions.push_back(part.positions[i]);
        if (!part.normals.empty()) out.normals.push_back(part.normals[i]);
      }
      id[i] = it->second;
    }
    for (const Simplex<3>& t : part.simplices) out.simplices.push_back({id[t[0]], id[t[1]], id[t[2]]});
  }
  return out;
}

absl::Status WriteDraco(const Mesh<3>& mesh, const std::string& path, const DracoOptions& options, bool world,
                        DracoReport* report) {
  ARISO_ASSIGN_OR_RETURN(const std::string bytes, EncodeDraco(mesh, options, world, report));
  return WriteFileBytes(path, bytes);
}

}  // namespace ariso
