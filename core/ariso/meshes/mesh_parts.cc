#include "ariso/meshes/mesh_parts.h"

#include <cmath>
#include <filesystem>
#include <span>
#include <system_error>
#include <vector>

#include "absl/strings/str_cat.h"
#include "ariso/base/status_macros.h"
#include "ariso/meshes/mesh_writer.h"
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

// Reads `count` items of T from `file`, `run` at a time, calling f on each run.
template <class T, class F>
absl::Status ReadRuns(io_internal::InputFile& file, uint64_t count, std::vector<T>& run, F&& f) {
  for (uint64_t done = 0; done < count;) {
    const size_t n = static_cast<size_t>(std::min<uint64_t>(kRun, count - done));
    run.resize(n);
    ARISO_ASSIGN_OR_RETURN(const int64_t got,
                           file.Read(reinterpret_cast<char*>(run.data()), static_cast<int64_t>(n * sizeof(T))));
    if (got != static_cast<int64_t>(n * sizeof(T))) {
      return absl::DataLossError(absl::StrCat(file.path(), ": the spool file is shorter than what was written"));
    }
    ARISO_RETURN_IF_ERROR(f());
    done += n;
  }
  return absl::OkStatus();
}

template <int D>
absl::Status CheckPart(const Mesh<D>& part, uint64_t vertices, bool any_vertices, bool normals) {
  const uint64_t n = part.positions.size();
  if (!part.normals.empty() && part.normals.size() != n) {
    return absl::InvalidArgumentError(
        absl::StrCat("a mesh part has ", part.normals.size(), " normals for ", n, " positions"));
  }
  if (n > 0 && any_vertices && normals != !part.normals.empty()) {
    return absl::InvalidArgumentError("mesh parts with normals and parts without");
  }
  for (const auto* points : {&part.positions, &part.normals}) {
    for (const Point<D>& p : *points) {
      for (float x : p) {
        if (!std::isfinite(x)) return absl::InvalidArgumentError("a mesh part has a non-finite coordinate");
      }
    }
  }
  for (const Simplex<D>& s : part.simplices) {
    for (uint32_t v : s) {
      if (v >= vertices + n) {
        return absl::InvalidArgumentError(
            absl::StrCat("a mesh part refers to vertex ", v, " but the mesh has ", vertices + n, " so far"));
      }
    }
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
  ARISO_RETURN_IF_ERROR(CheckPart(part, vertices_, any_vertices_, chunks_.normals));
  if (!part.positions.empty() && !any_vertices_) {
    any_vertices_ = true;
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
        ARISO_ASSIGN_OR_RETURN(const int64_t got,
                               normal_file.Read(reinterpret_cast<char*>(run.normals.data()),
                                                static_cast<int64_t>(run.normals.size() * sizeof(Point<D>))));
        if (got != static_cast<int64_t>(run.normals.size() * sizeof(Point<D>))) {
          return absl::DataLossError(
              absl::StrCat(normal_file.path(), ": the spool file is shorter than what was written"));
        }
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
