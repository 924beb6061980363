// What the PLY, OBJ and VTK writers of mesh_io.h share: the buffered file
// they stream through (no copy of the mesh) and the frame a point is written
// in (MeshWriteOptions::world). Internal to the meshes layer; the contract
// is mesh_io.h's.
//
//   BufferedWriter out(path);
//   ARISO_RETURN_IF_ERROR(out.status());
//   for (size_t i = 0; i < mesh.positions.size(); ++i) {
//     for (float x : OutputPosition(mesh, i, options)) out.Put(x, std::endian::little);
//   }
//   return out.Close();
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "ariso/base/mesh.h"
#include "ariso/meshes/mesh_io.h"
#include "ariso/volumes/io_common.h"

namespace ariso::mesh_io_internal {

// Buffered binary/text output over io_internal::OutputFile (1 MB of
// buffer); remembers the first error, so callers write on and check once at
// Close().
class BufferedWriter {
 public:
  // Opens (creates or truncates) `path`; a failure is in status().
  explicit BufferedWriter(const std::string& path);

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

  // Writes what is buffered and closes the file; the first error of the
  // open, the writes or the close.
  absl::Status Close();

 private:
  static constexpr size_t kBufferSize = size_t{1} << 20;

  void Flush();

  std::optional<io_internal::OutputFile> file_;
  std::string buffer_;
  absl::Status status_;
};

// Point i of the mesh as written: world (origin + spacing * position) when
// options.world, else grid index units.
Point<3> OutputPosition(const Mesh<3>& mesh, size_t i, const MeshWriteOptions& options);
// Normal i as written: in world space (NormalToWorld: divided by spacing,
// renormalized) when options.world, else as stored.
Point<3> OutputNormal(const Mesh<3>& mesh, size_t i, const MeshWriteOptions& options);

}  // namespace ariso::mesh_io_internal
