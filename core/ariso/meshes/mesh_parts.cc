#include "ariso/meshes/mesh_parts.h"

#include <algorithm>
#include <filesystem>
#include <span>
#include <system_error>
#include <vector>

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"
#include "ariso/meshes/mesh_writer.h"
#include "ariso/meshes/validate_mesh.h"
#include "ariso/volumes/io_common.h"

namespace ariso {
namespace {

using mesh_io_internal::BufferedWriter;

constexpr size_t kRun = 65536;

std::string SpoolPath(const std::string& path, const char* what) { return absl::StrCat(path, ".", what, ".spool"); }

template <class T>
void PutAll(BufferedWriter& out, std::span<const T> items) {
  out.Write(std::string_view(reinterpret_cast<const char*>(items.data()), items.size_bytes()));
}

// Fills `items` from `file`; DataLoss when the file ends before.
template <class T>
absl::Status ReadInto(io_internal::InputFile& file, std::vector<T>& items) {
  const auto bytes = static_cast<int64_t>(items.size() * sizeof(T));
  ARISO_ASSIGN_OR_RETURN(const int64_t got, file.Read(reinterpret_cast<char*>(items.data()), bytes));
  if (got != bytes) {
    return absl::DataLossError(absl::StrCat(file.path(), ": the spool file is shorter than what was written"));
  }
  return absl::OkStatus();
}

// Reads `count` items of T from `file`, `run` at a time, calling f on each run.
template <class T, class F>
absl::Status ReadRuns(io_internal::InputFile& file, uint64_t count, std::vector<T>& run, F&& f) {
  for (uint64_t done = 0; done < count;) {
    run.resize(static_cast<size_t>(std::min<uint64_t>(kRun, count - done)));
    ARISO_RETURN_IF_ERROR(ReadInto(file, run));
    ARISO_RETURN_IF_ERROR(f());
    done += run.size();
  }
  return absl::OkStatus();
}

}  // namespace

template <int D>
MeshPartsWriter<D>::MeshPartsWriter(std::string path, const Mesh<D>& frame, const MeshWriteOptions& options,
                                    const TetOptions& tet)
    : path_(std::move(path)), options_(options), tet_(tet) {
  chunks_.frame.grid_dims = frame.grid_dims;
  chunks_.frame.spacing = frame.spacing;
  chunks_.frame.origin = frame.origin;
}

template <int D>
absl::StatusOr<std::unique_ptr<MeshPartsWriter<D>>> MeshPartsWriter<D>::Open(const std::string& path,
                                                                             const Mesh<D>& frame,
                                                                             const MeshWriteOptions& options,
                                                                             const TetOptions& tet) {
  if (!WritesChunks(D, path)) {
    return absl::InvalidArgumentError(absl::StrCat("cannot write '", path, "' part by part: use ",
                                                   D == 3 ? ".ply, .obj or .vtk" : ".vtk or .tet",
                                                   D == 3 ? " (.drc and .glb are encoded from the whole mesh)" : ""));
  }
  std::unique_ptr<MeshPartsWriter> w(new MeshPartsWriter(path, frame, options, tet));
  w->positions_ = std::make_unique<BufferedWriter>(SpoolPath(path, "positions"));
  w->normals_ = std::make_unique<BufferedWriter>(SpoolPath(path, "normals"));
  w->simplices_file_ = std::make_unique<BufferedWriter>(SpoolPath(path, "simplices"));
  for (const auto* f : {&w->positions_, &w->normals_, &w->simplices_file_}) ARISO_RETURN_IF_ERROR((*f)->status());
  return w;
}

template <int D>
MeshPartsWriter<D>::~MeshPartsWriter() {
  for (auto* f : {&positions_, &normals_, &simplices_file_}) {
    if (*f != nullptr) (*f)->Close().IgnoreError();
  }
  RemoveSpool();
}

template <int D>
void MeshPartsWriter<D>::RemoveSpool() const {
  std::error_code ignored;
  for (const char* what : {"positions", "normals", "simplices"})
    std::filesystem::remove(SpoolPath(path_, what), ignored);
}

template <int D>
absl::Status MeshPartsWriter<D>::Add(const Mesh<D>& part) {
  if (positions_ == nullptr) return absl::FailedPreconditionError("the mesh parts writer is closed");
  ARISO_RETURN_IF_ERROR(ValidateMesh(part, vertices_));
  if (!part.positions.empty()) {
    if (vertices_ > 0 && chunks_.normals != !part.normals.empty()) {
      return absl::InvalidArgumentError("mesh parts with normals and parts without");
    }
    chunks_.normals = !part.normals.empty();
  }
  PutAll<Point<D>>(*positions_, part.positions);
  PutAll<Point<D>>(*normals_, part.normals);
  PutAll<Simplex<D>>(*simplices_file_, part.simplices);
  vertices_ += part.positions.size();
  simplices_ += part.simplices.size();
  for (const auto* f : {&positions_, &normals_, &simplices_file_}) ARISO_RETURN_IF_ERROR((*f)->status());
  return absl::OkStatus();
}

template <int D>
absl::Status MeshPartsWriter<D>::Close() {
  if (positions_ == nullptr) return absl::FailedPreconditionError("the mesh parts writer is closed");
  absl::Status spooled;
  for (auto* f : {&positions_, &normals_, &simplices_file_}) {
    absl::Status s = (*f)->Close();
    if (spooled.ok()) spooled = std::move(s);
    f->reset();
  }
  ARISO_RETURN_IF_ERROR(spooled);
  chunks_.vertices = vertices_;
  chunks_.simplices = simplices_;
  const std::string path = path_;
  const bool normals = chunks_.normals;
  const Mesh<D>& frame = chunks_.frame;
  chunks_.each_vertices = [path, normals, &frame](absl::FunctionRef<absl::Status(const Mesh<D>&)> f) -> absl::Status {
    ARISO_ASSIGN_OR_RETURN(io_internal::InputFile positions,
                           io_internal::InputFile::Open(SpoolPath(path, "positions")));
    ARISO_ASSIGN_OR_RETURN(io_internal::InputFile normal_file,
                           io_internal::InputFile::Open(SpoolPath(path, "normals")));
    Mesh<D> run;
    run.grid_dims = frame.grid_dims;
    run.spacing = frame.spacing;
    run.origin = frame.origin;
    const auto count = static_cast<uint64_t>(positions.size()) / sizeof(Point<D>);
    return ReadRuns(positions, count, run.positions, [&]() -> absl::Status {
      if (normals) {
        run.normals.resize(run.positions.size());
        ARISO_RETURN_IF_ERROR(ReadInto(normal_file, run.normals));
      }
      return f(run);
    });
  };
  chunks_.each_simplices = [path](absl::FunctionRef<absl::Status(std::span<const Simplex<D>>)> f) -> absl::Status {
    ARISO_ASSIGN_OR_RETURN(io_internal::InputFile file, io_internal::InputFile::Open(SpoolPath(path, "simplices")));
    std::vector<Simplex<D>> run;
    const auto count = static_cast<uint64_t>(file.size()) / sizeof(Simplex<D>);
    return ReadRuns(file, count, run, [&] { return f(run); });
  };
  absl::Status written = [&] {
    if constexpr (D == 3) {
      return WriteMesh(chunks_, path_, options_);
    } else {
      return WriteMesh(chunks_, path_, options_, tet_);
    }
  }();
  RemoveSpool();
  return written;
}

template class MeshPartsWriter<3>;
template class MeshPartsWriter<4>;

}  // namespace ariso
