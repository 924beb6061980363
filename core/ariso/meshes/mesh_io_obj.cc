// OBJ of mesh_io.h: the text writer and the reader.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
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

bool ParseFloat(std::string_view s, float& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

}  // namespace

absl::Status WriteObj(const MeshChunks<3>& mesh, const std::string& path, const MeshWriteOptions& options) {
  const bool normals = options.normals && mesh.normals;
  BufferedWriter out(path);
  ARISO_RETURN_IF_ERROR(out.status());
  out.Write("# written by ariso\n");
  const auto put = [&](const char* tag, const Point<3>& p) {
    out.Write(tag);
    for (float x : p) {
      out.Write(" ");
      out.PutText(x);
    }
    out.Write("\n");
  };
  ARISO_RETURN_IF_ERROR(mesh.each_vertices([&](const Mesh<3>& run) {
    for (size_t i = 0; i < run.positions.size(); ++i) put("v", OutputPosition(run, i, options));
    return out.status();
  }));
  if (normals) {
    ARISO_RETURN_IF_ERROR(mesh.each_vertices([&](const Mesh<3>& run) {
      for (size_t i = 0; i < run.normals.size(); ++i) put("vn", OutputNormal(run, i, options));
      return out.status();
    }));
  }
  ARISO_RETURN_IF_ERROR(mesh.each_simplices([&](std::span<const Simplex<3>> run) {
    for (const Simplex<3>& t : run) {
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
    return out.status();
  }));
  return out.Close();
}

absl::Status WriteObj(const Mesh<3>& mesh, const std::string& path, const MeshWriteOptions& options) {
  ARISO_RETURN_IF_ERROR(ValidateMesh(mesh));
  return WriteObj(ChunksOf(mesh), path, options);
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

absl::StatusOr<Mesh<3>> ReadObj(const std::string& path) {
  ARISO_ASSIGN_OR_RETURN(const std::string bytes, ReadFileBytes(path));
  return ParseObj(bytes, path);
}

}  // namespace ariso
