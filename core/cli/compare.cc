// ariso compare REFERENCE MESH: the geometric error between two meshes.
#include <algorithm>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "ariso/analysis/mesh_distance.h"
#include "ariso/base/json.h"
#include "ariso/meshes/mesh_io.h"
#include "ariso/product/extract_stats.h"
#include "cli_common.h"
#include "commands.h"
#include "stats_json.h"

namespace ariso::cli {
namespace {

struct CompareArgs {
  std::string reference;
  std::string mesh;
  std::string spacing;
};

absl::StatusOr<Mesh<3>> ReadAnyMesh(const std::string& path) {
  if (absl::EndsWithIgnoreCase(path, ".ply")) return ReadPly(path);
  if (absl::EndsWithIgnoreCase(path, ".obj")) return ReadObj(path);
  return absl::InvalidArgumentError(absl::StrCat(path, ": compare reads .ply or .obj meshes"));
}

}  // namespace

Command AddCompare(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* sub = app.add_subcommand(
      "compare",
      "Geometric error between two triangle meshes: for every vertex of each, the distance to the other's "
      "surface (mean, 99th percentile, max), as JSON on stdout. Meshes written by ariso are in world units; "
      "give the volume's --spacing to get voxel units.\n"
      "Example: ariso extract v.nrrd --iso 60 --full --out full.ply && ariso extract v.nrrd --iso 60 --out "
      "adaptive.ply && ariso compare full.ply adaptive.ply");
  sub->add_option("reference", args->reference, "Reference mesh (.ply or .obj), e.g. full resolution")->required();
  sub->add_option("mesh", args->mesh, "Mesh to compare (.ply or .obj)")->required();
  sub->add_option("--spacing", args->spacing, "SX,SY,SZ: world units per voxel, to report voxel units (default 1,1,1)");
  return [args] {
    std::vector<double> spacing = {1, 1, 1};
    if (!args->spacing.empty()) {
      const bool ok = ParseList(args->spacing, ',', &spacing) && spacing.size() == 3 &&
                      std::all_of(spacing.begin(), spacing.end(), [](double s) { return s > 0; });
      if (!ok) return Fail(absl::StrCat("--spacing wants three positive numbers SX,SY,SZ, not '", args->spacing, "'"));
    }
    auto reference = ReadAnyMesh(args->reference);
    if (!reference.ok()) return Fail(reference.status());
    auto mesh = ReadAnyMesh(args->mesh);
    if (!mesh.ok()) return Fail(mesh.status());
    for (Mesh<3>* m : {&*reference, &*mesh}) {
      for (auto& p : m->positions) {
        for (int k = 0; k < 3; ++k) p[k] = static_cast<float>(p[k] / spacing[k]);
      }
    }
    auto d = CompareMeshes(*reference, *mesh);
    if (!d.ok()) return Fail(d.status());
    JsonWriter j;
    j.BeginObject();
    j.Member("reference_triangles", static_cast<int64_t>(reference->simplices.size()));
    j.Member("mesh_triangles", static_cast<int64_t>(mesh->simplices.size()));
    WriteDistanceMembers(j, *d);
    j.EndObject();
    if (auto status = WriteText("-", j.str() + "\n"); !status.ok()) return Fail(status);
    return 0;
  };
}

}  // namespace ariso::cli
