#include "ariso/meshes/mesh_writer.h"

#include "ariso/base/mesh_world.h"

namespace ariso::mesh_io_internal {

BufferedWriter::BufferedWriter(const std::string& path) {
  auto file = io_internal::OutputFile::Open(path);
  if (file.ok()) {
    file_.emplace(std::move(*file));
  } else {
    status_ = file.status();
  }
  buffer_.reserve(kBufferSize);
}

absl::Status BufferedWriter::Close() {
  Flush();
  if (file_ && status_.ok()) status_ = file_->Close();
  file_.reset();
  return status_;
}

void BufferedWriter::Flush() {
  if (file_ && status_.ok() && !buffer_.empty()) status_ = file_->Write(buffer_.data(), buffer_.size());
  buffer_.clear();
}

Point<3> OutputPosition(const Mesh<3>& mesh, size_t i, const MeshWriteOptions& options) {
  return options.world ? ToWorld(mesh, mesh.positions[i]) : mesh.positions[i];
}

Point<3> OutputNormal(const Mesh<3>& mesh, size_t i, const MeshWriteOptions& options) {
  return options.world ? NormalToWorld(mesh, mesh.normals[i]) : mesh.normals[i];
}

}  // namespace ariso::mesh_io_internal
