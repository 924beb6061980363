#include "ariso/meshes/gltf.h"

#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"
#include "ariso/base/json.h"
#include "ariso/base/mesh_world.h"
#include "ariso/base/status_macros.h"
#include "ariso/meshes/validate_mesh.h"
#include "ariso/volumes/file_bytes.h"

namespace ariso {
namespace {

constexpr int kFloat = 5126, kUnsignedInt = 5125;                 // accessor component types
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;  // buffer view targets
constexpr int kTriangles = 4;
constexpr char kDraco[] = "KHR_draco_mesh_compression";

// A buffer view of `bin`: the bytes appended (4-byte aligned) and its JSON.
struct BufferViews {
  std::string bin;
  JsonWriter json;
  int count = 0;

  BufferViews() { json.BeginArray(); }
  int Add(const void* data, size_t bytes, int target) {
    const size_t offset = bin.size();
    bin.append(static_cast<const char*>(data), bytes);
    bin.resize((bin.size() + 3) / 4 * 4, '\0');
    json.BeginObject();
    json.Member("buffer", 0);
    json.Member("byteOffset", static_cast<int64_t>(offset));
    json.Member("byteLength", static_cast<int64_t>(bytes));
    if (target != 0) json.Member("target", target);
    json.EndObject();
    return count++;
  }
};

// One accessor; `view` < 0 for none (Draco). min/max for positions.
void Accessor(JsonWriter& j, int view, int component, int64_t count, const char* type,
              const PositionBox<3>* bounds = nullptr) {
  j.BeginObject();
  if (view >= 0) j.Member("bufferView", view);
  j.Member("componentType", component);
  j.Member("count", count);
  j.Member("type", type);
  if (bounds != nullptr) {
    j.ArrayMember("min", bounds->lo);
    j.ArrayMember("max", bounds->hi);
  }
  j.EndObject();
}

void AppendU32(std::string& s, uint32_t v) {
  char b[4];
  std::memcpy(b, &v, 4);  // glb is little-endian, as is every host ariso builds for
  s.append(b, 4);
}

}  // namespace

std::array<double, 12> GridFrameToWorld(const std::array<double, 3>& spacing, const std::array<double, 3>& origin,
                                        const std::array<double, 12>& index_to_world) {
  std::array<double, 12> m{};
  for (size_t r = 0; r < 3; ++r) {
    m[4 * r + 3] = index_to_world[4 * r + 3];
    for (size_t c = 0; c < 3; ++c) {
      m[4 * r + c] = index_to_world[4 * r + c] / spacing[c];
      m[4 * r + 3] -= m[4 * r + c] * origin[c];
    }
  }
  return m;
}

absl::StatusOr<std::string> EncodeGlb(const Mesh<3>& mesh, const GltfOptions& options) {
  ARISO_RETURN_IF_ERROR(ValidateMesh(mesh));
  const bool normals = options.normals && !mesh.normals.empty();
  BufferViews views;
  JsonWriter accessors;
  accessors.BeginArray();
  JsonWriter primitive;
  const bool has_mesh = !mesh.simplices.empty();
  if (has_mesh) {
    primitive.BeginObject();
    primitive.Key("attributes");
    primitive.BeginObject();
    primitive.Member("POSITION", 0);
    if (normals) primitive.Member("NORMAL", 1);
    primitive.EndObject();
    primitive.Member("indices", normals ? 2 : 1);
    primitive.Member("mode", kTriangles);
    if (options.draco) {
      DracoOptions draco = options.draco_options;
      draco.normals = normals;
      ARISO_ASSIGN_OR_RETURN(const std::string bytes, EncodeDraco(mesh, draco, options.world));
      // The accessors describe what a decoder gets back (Draco drops unused
      // points and splits non-manifold ones).
      ARISO_ASSIGN_OR_RETURN(const Mesh<3> decoded, DecodeDraco(bytes));
      const int view = views.Add(bytes.data(), bytes.size(), 0);
      const auto points = static_cast<int64_t>(decoded.positions.size());
      const PositionBox<3> bounds = PositionBounds(decoded, /*world=*/false);
      Accessor(accessors, -1, kFloat, points, "VEC3", &bounds);
      if (normals) Accessor(accessors, -1, kFloat, points, "VEC3");
      Accessor(accessors, -1, kUnsignedInt, 3 * static_cast<int64_t>(decoded.simplices.size()), "SCALAR");
      primitive.Key("extensions");
      primitive.BeginObject();
      primitive.Key(kDraco);
      primitive.BeginObject();
      primitive.Member("bufferView", view);
      primitive.Key("attributes");
      primitive.BeginObject();
      primitive.Member("POSITION", 0);  // Draco attribute unique ids (draco_codec.cc adds them in this order)
      if (normals) primitive.Member("NORMAL", 1);
      primitive.EndObject();
      primitive.EndObject();
      primitive.EndObject();
    } else {
      std::vector<Point<3>> positions(mesh.positions);
      if (options.world) {
        for (Point<3>& p : positions) p = ToWorld(mesh, p);
      }
      const auto points = static_cast<int64_t>(positions.size());
      const PositionBox<3> bounds = PositionBounds(mesh, options.world);  // of the floats written
      Accessor(accessors, views.Add(positions.data(), positions.size() * sizeof(Point<3>), kArrayBuffer), kFloat,
               points, "VEC3", &bounds);
      if (normals) {
        std::vector<Point<3>> n(mesh.normals);
        if (options.world) {
          for (Point<3>& v : n) v = NormalToWorld(mesh, v);
        }
        Accessor(accessors, views.Add(n.data(), n.size() * sizeof(Point<3>), kArrayBuffer), kFloat, points, "VEC3");
      }
      Accessor(accessors,
               views.Add(mesh.simplices.data(), mesh.simplices.size() * sizeof(Simplex<3>), kElementArrayBuffer),
               kUnsignedInt, 3 * static_cast<int64_t>(mesh.simplices.size()), "SCALAR");
    }
    primitive.EndObject();
  }
  accessors.EndArray();
  views.json.EndArray();

  JsonWriter j;
  j.BeginObject();
  j.Key("asset");
  j.BeginObject();
  j.Member("version", "2.0");
  j.Member("generator", "ariso");
  j.EndObject();
  if (has_mesh && options.draco) {
    j.ArrayMember("extensionsUsed", std::array<std::string_view, 1>{kDraco});
    j.ArrayMember("extensionsRequired", std::array<std::string_view, 1>{kDraco});
  }
  j.Member("scene", 0);
  j.Key("scenes");
  j.BeginArray();
  j.BeginObject();
  j.ArrayMember("nodes", std::array<int, 1>{0});
  j.EndObject();
  j.EndArray();
  j.Key("nodes");
  j.BeginArray();
  j.BeginObject();
  if (has_mesh) j.Member("mesh", 0);
  if (const auto& m = options.to_world) {  // glTF's matrix is column-major 4x4
    j.ArrayMember("matrix", std::array<double, 16>{(*m)[0], (*m)[4], (*m)[8], 0, (*m)[1], (*m)[5], (*m)[9], 0, (*m)[2],
                                                   (*m)[6], (*m)[10], 0, (*m)[3], (*m)[7], (*m)[11], 1});
  }
  j.EndObject();
  j.EndArray();
  if (has_mesh) {
    j.Key("meshes");
    j.BeginArray();
    j.BeginObject();
    j.Key("primitives");
    j.Raw(absl::StrCat("[", primitive.str(), "]"));
    j.EndObject();
    j.EndArray();
    j.Key("accessors");
    j.Raw(accessors.str());
    j.Key("bufferViews");
    j.Raw(views.json.str());
    j.Key("buffers");
    j.BeginArray();
    j.BeginObject();
    j.Member("byteLength", static_cast<int64_t>(views.bin.size()));
    j.EndObject();
    j.EndArray();
  }
  j.EndObject();

  // GLB: a 12-byte header, the JSON chunk (padded with spaces) and the
  // binary chunk (padded with zeros), each chunk 4-byte aligned.
  std::string json = j.str();
  json.resize((json.size() + 3) / 4 * 4, ' ');
  const size_t total = 12 + 8 + json.size() + (views.bin.empty() ? 0 : 8 + views.bin.size());
  if (total > std::numeric_limits<uint32_t>::max()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the mesh needs ", total, " bytes of glb, more than its 4 GiB limit"));
  }
  std::string glb;
  glb.reserve(total);
  AppendU32(glb, 0x46546C67);  // "glTF"
  AppendU32(glb, 2);
  AppendU32(glb, static_cast<uint32_t>(total));
  AppendU32(glb, static_cast<uint32_t>(json.size()));
  AppendU32(glb, 0x4E4F534A);  // "JSON"
  glb += json;
  if (!views.bin.empty()) {
    AppendU32(glb, static_cast<uint32_t>(views.bin.size()));
    AppendU32(glb, 0x004E4942);  // "BIN\0"
    glb += views.bin;
  }
  return glb;
}

absl::Status WriteGlb(const Mesh<3>& mesh, const std::string& path, const GltfOptions& options) {
  auto glb = EncodeGlb(mesh, options);
  if (!glb.ok()) return absl::Status(glb.status().code(), absl::StrCat(path, ": ", glb.status().message()));
  return WriteFileBytes(path, *glb);
}

}  // namespace ariso
