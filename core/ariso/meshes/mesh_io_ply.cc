// PLY of mesh_io.h: the binary little-endian writer and the reader.
#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <vector>

#include "absl/strings/str_cat.h"
#include "ariso/base/scalar_type.h"
#include "ariso/base/status_macros.h"
#include "ariso/meshes/mesh_io.h"
#include "ariso/meshes/mesh_reader.h"
#include "ariso/meshes/mesh_writer.h"

namespace ariso {
namespace {

using mesh_io_internal::AddFan;
using mesh_io_internal::BufferedWriter;
using mesh_io_internal::OutputNormal;
using mesh_io_internal::OutputPosition;
using mesh_io_internal::SplitWords;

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

absl::Status WritePly(const MeshChunks<3>& mesh, const std::string& path, const MeshWriteOptions& options) {
  constexpr auto kLittle = std::endian::little;
  const uint64_t n = mesh.vertices;
  const bool normals = options.normals && mesh.normals;
  const bool signed_indices = n <= static_cast<uint64_t>(std::numeric_limits<int32_t>::max()) + 1;
  BufferedWriter out(path);
  ARISO_RETURN_IF_ERROR(out.status());
  out.Write(absl::StrCat("ply\nformat binary_little_endian 1.0\ncomment written by ariso\nelement vertex ", n,
                         "\nproperty float x\nproperty float y\nproperty float z\n",
                         normals ? "property float nx\nproperty float ny\nproperty float nz\n" : "", "element face ",
                         mesh.simplices, "\nproperty list uchar ", signed_indices ? "int" : "uint",
                         " vertex_indices\nend_header\n"));
  ARISO_RETURN_IF_ERROR(mesh.each_vertices([&](const Mesh<3>& run) {
    for (size_t i = 0; i < run.positions.size(); ++i) {
      for (float x : OutputPosition(run, i, options)) out.Put(x, kLittle);
      if (normals) {
        for (float x : OutputNormal(run, i, options)) out.Put(x, kLittle);
      }
    }
    return out.status();
  }));
  ARISO_RETURN_IF_ERROR(mesh.each_simplices([&](std::span<const Simplex<3>> run) {
    for (const Simplex<3>& t : run) {
      out.Put(uint8_t{3}, kLittle);
      for (uint32_t v : t) out.Put(v, kLittle);  // same bytes as int32 for v < 2^31
    }
    return out.status();
  }));
  return out.Close();
}

absl::Status WritePly(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options) {
  ARISO_RETURN_IF_ERROR(ValidateMesh(mesh));
  return WritePly(ChunksOf(mesh), path, options);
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

absl::StatusOr<Mesh<3>> ReadPly(const std::string& path) {
  ARISO_ASSIGN_OR_RETURN(const std::string bytes, ReadFileBytes(path));
  return ParsePly(bytes, path);
}

}  // namespace ariso
