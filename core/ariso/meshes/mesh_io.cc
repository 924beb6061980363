#include "ariso/meshes/mesh_io.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "ariso/base/scalar_type.h"
#include "ariso/base/status_macros.h"
#include "ariso/volumes/io_common.h"

namespace ariso {
namespace {

// Buffered binary/text output over io_internal::OutputFile; remembers the
// first error.
class BufferedWriter {
 public:
  explicit BufferedWriter(const std::string& path) {
    auto file = io_internal::OutputFile::Open(path);
    if (file.ok()) {
      file_.emplace(std::move(*file));
    } else {
      status_ = file.status();
    }
    buffer_.reserve(kBufferSize);
  }

  const absl::Status& status() const { return status_; }

  void Write(std::string_view bytes) {
    buffer_.append(bytes.data(), bytes.size());
    if (buffer_.size() >= kBufferSize) Flush();
  }

  template <class T>
  void Put(T value, std::endian order) {
    auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(value);
    if (order != std::endian::native) std::reverse(bytes.begin(), bytes.end());
    Write(std::string_view(bytes.data(), bytes.size()));
  }

  // Text form of a number that reads back to the same value.
  template <class T>
  void PutText(T value) {
    char text[32];
    const auto r = std::to_chars(text, text + sizeof(text), value);
    Write(std::string_view(text, static_cast<size_t>(r.ptr - text)));
  }

  absl::Status Close() {
    Flush();
    if (file_ && status_.ok()) status_ = file_->Close();
    file_.reset();
    return status_;
  }

 private:
  static constexpr size_t kBufferSize = size_t{1} << 20;

  void Flush() {
    if (file_ && status_.ok() && !buffer_.empty()) status_ = file_->Write(buffer_.data(), buffer_.size());
    buffer_.clear();
  }

  std::optional<io_internal::OutputFile> file_;
  std::string buffer_;
  absl::Status status_;
};

Point<3> OutputPosition(const Mesh<3>& mesh, size_t i, const MeshWriteOptions& options) {
  return options.world ? ToWorld(mesh, mesh.positions[i]) : mesh.positions[i];
}

Point<3> OutputNormal(const Mesh<3>& mesh, size_t i, const MeshWriteOptions& options) {
  return options.world ? NormalToWorld(mesh, mesh.normals[i]) : mesh.normals[i];
}

std::string Extension(const std::string& path) {
  return absl::AsciiStrToLower(std::filesystem::path(path).extension().string());
}

// Legacy VTK, shared by triangles (D = 3) and tetrahedra in R^4 (D = 4).
template <int D>
absl::Status WriteVtkImpl(const Mesh<D>& mesh, const std::string& path, const MeshWriteOptions& options) {
  ARISO_RETURN_IF_ERROR(ValidateMesh(mesh));
  const uint64_t cells = mesh.simplices.size();
  const uint64_t cell_ints = cells * (D + 1);
  if (cell_ints > static_cast<uint64_t>(std::numeric_limits<int32_t>::max()) ||
      mesh.positions.size() > static_cast<uint64_t>(std::numeric_limits<int32_t>::max())) {
    return absl::InvalidArgumentError(
        absl::StrCat("cannot write '", path, "': ", cells, " cells are too many for legacy VTK's 32-bit ints"));
  }
  constexpr auto kBig = std::endian::big;
  BufferedWriter out(path);
  ARISO_RETURN_IF_ERROR(out.status());
  const uint64_t n = mesh.positions.size();
  out.Write(
      D == 4 ? "# vtk DataFile Version 3.0\nariso tetrahedra in R^4: POINTS are x y z, scalar w is the 4th coordinate\n"
             : "# vtk DataFile Version 3.0\nariso triangle mesh\n");
  out.Write(absl::StrCat("BINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS ", n, " float\n"));
  for (uint64_t i = 0; i < n; ++i) {
    const Point<D> p = options.world ? ToWorld(mesh, mesh.positions[i]) : mesh.positions[i];
    for (int a = 0; a < 3; ++a) out.Put(p[a], kBig);
  }
  out.Write(absl::StrCat("\nCELLS ", cells, " ", cell_ints, "\n"));
  for (const Simplex<D>& s : mesh.simplices) {
    out.Put(int32_t{D}, kBig);
    for (uint32_t v : s) out.Put(static_cast<int32_t>(v), kBig);
  }
  out.Write(absl::StrCat("\nCELL_TYPES ", cells, "\n"));
  constexpr int32_t kCellType = D == 3 ? 5 : 10;  // VTK_TRIANGLE, VTK_TETRA
  for (uint64_t c = 0; c < cells; ++c) out.Put(kCellType, kBig);
  out.Write("\n");
  if constexpr (D == 4) {
    out.Write(absl::StrCat("POINT_DATA ", n, "\nSCALARS w float 1\nLOOKUP_TABLE default\n"));
    for (uint64_t i = 0; i < n; ++i) {
      const Point<4> p = options.world ? ToWorld(mesh, mesh.positions[i]) : mesh.positions[i];
      out.Put(p[3], kBig);
    }
    out.Write("\n");
  } else {
    if (options.normals && !mesh.normals.empty()) {
      out.Write(absl::StrCat("POINT_DATA ", n, "\nNORMALS normals float\n"));
      for (uint64_t i = 0; i < n; ++i) {
        const Point<3> v = OutputNormal(mesh, i, options);
        for (int a = 0; a < 3; ++a) out.Put(v[a], kBig);
      }
      out.Write("\n");
    }
  }
  return out.Close();
}

// ---- Reading -------------------------------------------------------------

// PLY property type names.
std::optional<ScalarType> ParsePlyType(std::string_view name) {
  static constexpr std::pair<std::string_view, ScalarType> kNames[] = {
      {"char", ScalarType::kInt8},      {"int8", ScalarType::kInt8},       {"uchar", ScalarType::kUint8},
      {"uint8", ScalarType::kUint8},    {"short", ScalarType::kInt16},     {"int16", ScalarType::kInt16},
      {"ushort", ScalarType::kUint16},  {"uint16", ScalarType::kUint16},   {"int", ScalarType::kInt32},
      {"int32", ScalarType::kInt32},    {"uint", ScalarType::kUint32},     {"uint32", ScalarType::kUint32},
      {"float", ScalarType::kFloat32},  {"float32", ScalarType::kFloat32}, {"double", ScalarType::kFloat64},
      {"float64", ScalarType::kFloat64}};
  for (const auto& [n, t] : kNames) {
    if (n == name) return t;
  }
  return std::nullopt;
}

bool IsIntegral(ScalarType t) { return t != ScalarType::kFloat32 && t != ScalarType::kFloat64; }

struct PlyProperty {
  std::string name;
  ScalarType type;
  bool is_list = false;
  ScalarType count_type = ScalarType::kUint8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;

  uint64_t MinRecordBytes() const {
    uint64_t b = 0;
    for (const PlyProperty& p : properties) b += ScalarSize(p.is_list ? p.count_type : p.type);
    return b;
  }
};

// Little-endian reader over the PLY body with bounds checks.
class PlyCursor {
 public:
  PlyCursor(std::string_view bytes, size_t pos) : bytes_(bytes), pos_(pos) {}
  size_t remaining() const { return bytes_.size() - pos_; }

  template <class T>
  T Take() {
    std::array<char, sizeof(T)> raw;
    std::memcpy(raw.data(), bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    if (std::endian::native != std::endian::little) std::reverse(raw.begin(), raw.end());
    return std::bit_cast<T>(raw);
  }

  // Reads one value; false when the body is too short.
  bool Read(ScalarType t, double& out) {
    if (remaining() < ScalarSize(t)) return false;
    switch (t) {
      case ScalarType::kInt8: out = Take<int8_t>(); break;
      case ScalarType::kUint8: out = Take<uint8_t>(); break;
      case ScalarType::kInt16: out = Take<int16_t>(); break;
      case ScalarType::kUint16: out = Take<uint16_t>(); break;
      case ScalarType::kInt32: out = Take<int32_t>(); break;
      case ScalarType::kUint32: out = Take<uint32_t>(); break;
      case ScalarType::kFloat32: out = Take<float>(); break;
      case ScalarType::kFloat64: out = Take<double>(); break;
    }
    return true;
  }

 private:
  std::string_view bytes_;
  size_t pos_;
};

bool ParseUint(std::string_view s, uint64_t& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool ParseFloat(std::string_view s, float& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

// Splits a polygon into a triangle fan; false when it has fewer than 3 corners.
bool AddFan(const std::vector<uint32_t>& corners, std::vector<Simplex<3>>& out) {
  if (corners.size() < 3) return false;
  for (size_t k = 1; k + 1 < corners.size(); ++k) out.push_back({corners[0], corners[k], corners[k + 1]});
  return true;
}

// Parses the PLY header; on success `body` is the offset of the first data byte.
absl::Status ParsePlyHeader(std::string_view bytes, const std::string& name, std::vector<PlyElement>& elements,
                            size_t& body) {
  auto bad = [&](std::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat("'", name, "' is not a readable PLY file: ", std::string(why)));
  };
  size_t pos = 0;
  bool saw_format = false;
  for (int line_no = 0;; ++line_no) {
    const size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) return bad("no end_header line");
    const std::string_view line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    const std::vector<std::string_view> w = SplitWords(line);
    if (line_no == 0) {
      if (w.size() != 1 || w[0] != "ply") return bad("it does not start with 'ply'");
      continue;
    }
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") break;
    if (w[0] == "format") {
      if (w.size() != 3 || w[1] != "binary_little_endian") {
        return bad(
            absl::StrCat("unsupported format line '", std::string(line), "' (only binary_little_endian is read)"));
      }
      saw_format = true;
    } else if (w[0] == "element") {
      PlyElement e;
      if (w.size() != 3 || !ParseUint(w[2], e.count)) return bad(absl::StrCat("bad line '", std::string(line), "'"));
      e.name = std::string(w[1]);
      elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      if (elements.empty()) return bad("property before any element");
      PlyProperty p;
      std::optional<ScalarType> t, c;
      if (w.size() == 5 && w[1] == "list" && (c = ParsePlyType(w[2])) && (t = ParsePlyType(w[3])) && IsIntegral(*c)) {
        p.is_list = true;
        p.count_type = *c;
        p.type = *t;
        p.name = std::string(w[4]);
      } else if (w.size() == 3 && (t = ParsePlyType(w[1]))) {
        p.type = *t;
        p.name = std::string(w[2]);
      } else {
        return bad(absl::StrCat("bad line '", std::string(line), "'"));
      }
      elements.back().properties.push_back(std::move(p));
    } else {
      return bad(absl::StrCat("unknown header line '", std::string(line), "'"));
    }
  }
  if (!saw_format) return bad("no format line");
  body = pos;
  return absl::OkStatus();
}

}  // namespace

absl::Status WritePly(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options) {
  ARISO_RETURN_IF_ERROR(ValidateMesh(mesh));
  constexpr auto kLittle = std::endian::little;
  const uint64_t n = mesh.positions.size();
  const bool normals = options.normals && !mesh.normals.empty();
  const bool signed_indices = n <= static_cast<uint64_t>(std::numeric_limits<int32_t>::max()) + 1;
  BufferedWriter out(path);
  ARISO_RETURN_IF_ERROR(out.status());
  out.Write(absl::StrCat("ply\nformat binary_little_endian 1.0\ncomment written by ariso\nelement vertex ", n,
                         "\nproperty float x\nproperty float y\nproperty float z\n",
                         normals ? "property float nx\nproperty float ny\nproperty float nz\n" : "", "element face ",
                         mesh.simplices.size(), "\nproperty list uchar ", signed_indices ? "int" : "uint",
                         " vertex_indices\nend_header\n"));
  for (uint64_t i = 0; i < n; ++i) {
    for (float x : OutputPosition(mesh, i, options)) out.Put(x, kLittle);
    if (normals) {
      for (float x : OutputNormal(mesh, i, options)) out.Put(x, kLittle);
    }
  }
  for (const Simplex<3>& t : mesh.simplices) {
    out.Put(uint8_t{3}, kLittle);
    for (uint32_t v : t) out.Put(v, kLittle);  // same bytes as int32 for v < 2^31
  }
  return out.Close();
}

absl::Status WriteObj(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options) {
  ARISO_RETURN_IF_ERROR(ValidateMesh(mesh));
  const bool normals = options.normals && !mesh.normals.empty();
  BufferedWriter out(path);
  ARISO_RETURN_IF_ERROR(out.status());
  out.Write("# written by ariso\n");
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const Point<3> p = OutputPosition(mesh, i, options);
    out.Write("v");
    for (float x : p) {
      out.Write(" ");
      out.PutText(x);
    }
    out.Write("\n");
  }
  if (normals) {
    for (size_t i = 0; i < mesh.normals.size(); ++i) {
      out.Write("vn");
      for (float x : OutputNormal(mesh, i, options)) {
        out.Write(" ");
        out.PutText(x);
      }
      out.Write("\n");
    }
  }
  for (const Simplex<3>& t : mesh.simplices) {
    out.Write("f");
    for (uint32_t v : t) {
      out.Write(" ");
      out.PutText(uint64_t{v} + 1);
      if (normals) {
        out.Write("//");
        out.PutText(uint64_t{v} + 1);
      }
    }
    out.Write("\n");
  }
  return out.Close();
}

absl::Status WriteVtk(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options) {
  return WriteVtkImpl(mesh, path, options);
}

absl::Status WriteVtk(const Mesh<4>& mesh, const std::string& path, const MeshWriteOptions& options) {
  return WriteVtkImpl(mesh, path, options);
}

absl::Status WriteMesh(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options,
                       const DracoOptions& draco) {
  const std::string ext = Extension(path);
  if (ext == ".ply") return WritePly(mesh, path, options);
  if (ext == ".obj") return WriteObj(mesh, path, options);
  if (ext == ".vtk") return WriteVtk(mesh, path, options);
  if (ext == ".drc") return WriteDraco(mesh, path, draco, options.world);
  if (ext == ".glb") {
    GltfOptions gltf{
        .draco = options.glb_draco, .draco_options = draco, .normals = options.normals, .world = options.world};
    if (const auto& m = options.index_to_world)
      gltf.to_world = options.world ? GridFrameToWorld(mesh.spacing, mesh.origin, *m) : *m;
    return WriteGlb(mesh, path, gltf);
  }
  return absl::InvalidArgumentError(absl::StrCat("cannot write a triangle mesh to '", path, "': unknown extension '",
                                                 ext, "' (use .ply, .obj, .drc, .glb or .vtk)"));
}

absl::Status WriteMesh(const Mesh<4>& mesh, const std::string& path, const MeshWriteOptions& options,
                       const TetOptions& tet) {
  const std::string ext = Extension(path);
  if (ext == ".vtk") return WriteVtk(mesh, path, options);
  if (ext == ".tet") {
    ARISO_ASSIGN_OR_RETURN(std::string bytes, EncodeTet(mesh, tet));
    return WriteFileBytes(path, bytes);
  }
  return absl::InvalidArgumentError(absl::StrCat("cannot write a 4D tetrahedral mesh to '", path,
                                                 "': unknown extension '", ext, "' (tetrahedra go to .vtk or .tet)"));
}

absl::StatusOr<Mesh<3>> ParsePly(std::string_view bytes, const std::string& name) {
  std::vector<PlyElement> elements;
  size_t body = 0;
  ARISO_RETURN_IF_ERROR(ParsePlyHeader(bytes, name, elements, body));
  auto bad = [&](std::string_view why) {
    return absl::InvalidArgumentError(absl::StrCat("'", name, "' is not a readable PLY file: ", std::string(why)));
  };

  Mesh<3> mesh;
  uint64_t num_vertices = 0;
  bool have_vertices = false;
  PlyCursor cur(bytes, body);
  std::vector<uint32_t> corners;
  for (const PlyElement& e : elements) {
    const uint64_t min_bytes = e.MinRecordBytes();
    if (min_bytes == 0) continue;  // no properties: no data
    if (e.count > cur.remaining() / min_bytes) {
      return bad(absl::StrCat("element '", e.name, "' claims ", e.count, " records but the file is too short"));
    }
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    // Slots of x y z nx ny nz (-1 when absent) and of the face index list.
    std::array<int, 6> slot;
    slot.fill(-1);
    int index_list = -1;
    for (int k = 0; k < static_cast<int>(e.properties.size()); ++k) {
      const PlyProperty& p = e.properties[k];
      static constexpr std::string_view kAxes[6] = {"x", "y", "z", "nx", "ny", "nz"};
      for (int a = 0; a < 6; ++a) {
        if (is_vertex && !p.is_list && p.name == kAxes[a]) slot[a] = k;
      }
      if (is_face && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
        if (!IsIntegral(p.type)) return bad("face indices are not integers");
        index_list = k;
      }
    }
    if (is_vertex) {
      if (have_vertices) return bad("two vertex elements");
      if (slot[0] < 0 || slot[1] < 0 || slot[2] < 0) return bad("vertex element lacks x, y or z");
      have_vertices = true;
      num_vertices = e.count;
      mesh.positions.resize(e.count);
      if (slot[3] >= 0 && slot[4] >= 0 && slot[5] >= 0) mesh.normals.resize(e.count);
    }
    if (is_face && index_list < 0) return bad("face element has no vertex_indices list");
    if (is_face) mesh.simplices.reserve(e.count);
    std::vector<double> values(e.properties.size());
    for (uint64_t r = 0; r < e.count; ++r) {
      for (int k = 0; k < static_cast<int>(e.properties.size()); ++k) {
        const PlyProperty& p = e.properties[k];
        if (!p.is_list) {
          if (!cur.Read(p.type, values[k])) return bad(absl::StrCat("element '", e.name, "' is truncated"));
          continue;
        }
        double count = 0;
        if (!cur.Read(p.count_type, count) || count < 0) {
          return bad(absl::StrCat("element '", e.name, "' is truncated or has a negative list size"));
        }
        const uint64_t c = static_cast<uint64_t>(count);
        if (c > cur.remaining() / ScalarSize(p.type)) return bad(absl::StrCat("element '", e.name, "' is truncated"));
        if (is_face && k == index_list) corners.clear();
        for (uint64_t j = 0; j < c; ++j) {
          double v = 0;
          cur.Read(p.type, v);
          if (is_face && k == index_list) {
            if (v < 0 || v > static_cast<double>(std::numeric_limits<uint32_t>::max())) {
              return bad(absl::StrCat("face ", r, " has vertex index ", v));
            }
            corners.push_back(static_cast<uint32_t>(v));
          }
        }
      }
      if (is_vertex) {
        for (int a = 0; a < 3; ++a) mesh.positions[r][a] = static_cast<float>(values[slot[a]]);
        if (!mesh.normals.empty()) {
          for (int a = 0; a < 3; ++a) mesh.normals[r][a] = static_cast<float>(values[slot[3 + a]]);
        }
      }
      if (is_face && !AddFan(corners, mesh.simplices)) {
        return bad(absl::StrCat("face ", r, " has ", corners.size(), " vertices"));
      }
    }
  }
  for (size_t f = 0; f < mesh.simplices.size(); ++f) {
    for (uint32_t v : mesh.simplices[f]) {
      if (v >= num_vertices) return bad(absl::StrCat("a face refers to vertex ", v, " of ", num_vertices));
    }
  }
  for (const auto* points : {&mesh.positions, &mesh.normals}) {
    for (const Point<3>& p : *points) {
      for (float x : p) {
        if (!std::isfinite(x)) return bad("a vertex has a non-finite coordinate");
      }
    }
  }
  return mesh;
}

absl::StatusOr<Mesh<3>> ParseObj(std::string_view bytes, const std::string& name) {
  Mesh<3> mesh;
  std::vector<Point<3>> normals;
  std::vector<Simplex<3>> normal_faces;  // normal index per corner, UINT32_MAX when none
  std::vector<uint32_t> corners, corner_normals;
  size_t pos = 0;
  for (uint64_t line_no = 1; pos < bytes.size(); ++line_no) {
    size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) eol = bytes.size();
    const std::string_view line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    auto bad = [&](std::string_view why) {
      return absl::InvalidArgumentError(absl::StrCat("'", name, "' line ", line_no, ": ", std::string(why), ": '",
                                                     std::string(line.substr(0, 80)), "'"));
    };
    const std::vector<std::string_view> w = SplitWords(line);
    if (w.empty() || w[0].front() == '#') continue;
    if (w[0] == "v" || w[0] == "vn") {
      if (w.size() < 4) return bad("fewer than 3 coordinates");
      Point<3> p;
      for (int a = 0; a < 3; ++a) {
        if (!ParseFloat(w[1 + a], p[a])) return bad("bad or non-finite number");
      }
      if (mesh.positions.size() >= std::numeric_limits<uint32_t>::max()) return bad("too many vertices");
      (w[0] == "v" ? mesh.positions : normals).push_back(p);
    } else if (w[0] == "f") {
      corners.clear();
      corner_normals.clear();
      for (size_t k = 1; k < w.size(); ++k) {
        // a, a/t, a//n or a/t/n; negative indices count back from the last one.
        const std::string_view tok = w[k];
        const size_t slash = tok.find('/');
        const size_t slash2 = slash == std::string_view::npos ? slash : tok.find('/', slash + 1);
        auto resolve = [](std::string_view s, size_t count, uint32_t& out) {
          int64_t i;
          const auto r = std::from_chars(s.data(), s.data() + s.size(), i);
          if (r.ec != std::errc() || r.ptr != s.data() + s.size() || i == 0) return false;
          const int64_t z = i > 0 ? i - 1 : static_cast<int64_t>(count) + i;
          if (z < 0 || z >= static_cast<int64_t>(count)) return false;
          out = static_cast<uint32_t>(z);
          return true;
        };
        uint32_t v, nv = UINT32_MAX;
        if (!resolve(tok.substr(0, slash), mesh.positions.size(), v)) return bad("bad vertex index");
        if (slash2 != std::string_view::npos && !resolve(tok.substr(slash2 + 1), normals.size(), nv)) {
          return bad("bad normal index");
        }
        corners.push_back(v);
        corner_normals.push_back(nv);
      }
      if (!AddFan(corners, mesh.simplices) || !AddFan(corner_normals, normal_faces)) {
        return bad("a face needs at least 3 vertices");
      }
    }
  }
  if (!normals.empty() && normals.size() == mesh.positions.size() && normal_faces == mesh.simplices) {
    mesh.normals = std::move(normals);
  }
  return mesh;
}

absl::StatusOr<Mesh<3>> ReadPly(const std::string& path) {
  ARISO_ASSIGN_OR_RETURN(const std::string bytes, ReadFileBytes(path));
  return ParsePly(bytes, path);
}

absl::StatusOr<Mesh<3>> ReadObj(const std::string& path) {
  ARISO_ASSIGN_OR_RETURN(const std::string bytes, ReadFileBytes(path));
  return ParseObj(bytes, path);
}

}  // namespace ariso
