// The `ariso` command line, run as a real process.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "ariso/meshes/draco_codec.h"
#include "ariso/meshes/mesh_io.h"
#include "ariso/meshes/tet_codec.h"
#include "test_util.h"

namespace ariso {
namespace {

testing::CommandResult Ariso(const std::string& args) { return testing::Run(ARISO_CLI " " + args); }

using testing::JsonQuery;

// One line on stderr, starting with "ariso: ".
void ExpectOneLineError(const testing::CommandResult& r, const std::string& needle) {
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.err.rfind("ariso: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
}

// The stages of a stats JSON (`d`) took no more than the whole command.
const std::string kStagesInTotal = "sum(v for k, v in d['seconds'].items() if k != 'total') <= d['seconds']['total']";

TEST(Cli, TriangleStatsHaveTheDocumentedKeys) {
  const std::string dir = testing::TempDir();
  const auto r = Ariso("extract synth:torus:40 --full --out " + dir + "/t.ply --stats " + dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string s = dir + "/s.json";
  EXPECT_EQ(JsonQuery(s, "d['dimension'], d['mode'], d['isovalue'], d['grid']"), "3 full 0 [40, 40, 40]");
  EXPECT_EQ(JsonQuery(s, "d['tetrahedra'], d['triangles'] > 1000, d['vertices'] > 500"), "0 True True");
  EXPECT_EQ(JsonQuery(s,
                      "[d['topology'][k] for k in ('components', 'euler', 'euler_per_component', "
                      "'boundary_edges', 'border_boundary_edges', 'nonmanifold_edges', 'orientation_consistent')]"),
            "[1, 0, [0], 0, 0, 0, True]");
  EXPECT_EQ(JsonQuery(s, "sorted(k for k in ('load', 'extract', 'total') if d['seconds'][k] > 0), " + kStagesInTotal),
            "['extract', 'load', 'total'] True");
  EXPECT_GT(testing::ReadFile(dir + "/t.ply").size(), 1000u);
}

TEST(Cli, TetrahedronStatsHaveTheDocumentedKeys) {
  const std::string dir = testing::TempDir();
  const auto r = Ariso("extract synth:moving-spheres:24,24,24,12 --iso 0.5 --full --out " + dir + "/m.vtk --stats " +
                       dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string s = dir + "/s.json";
  EXPECT_EQ(JsonQuery(s, "d['dimension'], d['triangles'], d['tetrahedra'] > 1000, d['grid']"),
            "4 0 True [24, 24, 24, 12]");
  EXPECT_EQ(JsonQuery(s,
                      "[d['topology'][k] for k in ('boundary_faces', 'nonmanifold_faces', "
                      "'orientation_consistent')], d['topology']['border_boundary_faces'] > 0"),
            "[0, 0, True] True");
  EXPECT_EQ(testing::ReadFile(dir + "/m.vtk").rfind("# vtk DataFile Version", 0), 0u);
}

TEST(Cli, AdaptiveIsTheDefaultAndReportsItsStages) {
  const std::string dir = testing::TempDir();
  const auto r = Ariso("extract synth:torus:40 --out " + dir + "/a.ply --error --stats " + dir + "/a.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string s = dir + "/a.json";
  EXPECT_EQ(JsonQuery(s, "d['mode'], d['band'], d['max_box'], d['ratio'], d['min_component']"),
            "adaptive [0, 0] 8 4 0");
  EXPECT_EQ(JsonQuery(s, "d['boxes'] > 100, d['elements'] > 100, d['hanging_moved'] > 0"), "True True True");
  EXPECT_EQ(JsonQuery(s,
                      "sorted(k for k in ('flags', 'partition', 'conform', 'extract') if d['seconds'][k] > 0), "
                      "d['seconds']['cleanup'] >= 0, " +
                          kStagesInTotal),
            "['conform', 'extract', 'flags', 'partition'] True True");
  EXPECT_EQ(JsonQuery(s,
                      "[d['topology'][k] for k in ('components', 'euler', 'boundary_edges', 'nonmanifold_edges', "
                      "'orientation_consistent')]"),
            "[1, 0, 0, 0, True]");
  EXPECT_EQ(JsonQuery(s, "0 < d['error']['reference_to_mesh']['mean'] < 1, d['error']['mesh_to_reference']['max'] < 2"),
            "True True");
  // ariso compare reads both meshes back and agrees in size.
  ASSERT_EQ(Ariso("extract synth:torus:40 --full --out " + dir + "/f.ply").exit_code, 0);
  const auto c = Ariso("compare " + dir + "/f.ply " + dir + "/a.ply");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  testing::WriteFile(dir + "/c.json", c.out);
  EXPECT_EQ(JsonQuery(dir + "/c.json",
                      "d['mesh_triangles'] < d['reference_triangles'] / 4, "
                      "d['reference_to_mesh']['p99'] >= d['reference_to_mesh']['mean'] > 0"),
            "True True");
  // A band and a cleanup.
  const auto b = Ariso("extract synth:torus:40 --band -0.05:0.1 --min-component 10 --max-box 16 --ratio 2 --stats -");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  testing::WriteFile(dir + "/b.json", b.out);
  EXPECT_EQ(JsonQuery(dir + "/b.json", "d['band'], d['max_box'], d['ratio'], d['topology']['boundary_edges']"),
            "[-0.05, 0.1] 16 2 0");
}

TEST(Cli, AdaptiveOptionsFailClearly) {
  ExpectOneLineError(Ariso("extract synth:sphere:10 --band 0.6:0.7"), "outside the band");
  ExpectOneLineError(Ariso("extract synth:sphere:10 --band 0.7"), "LO:HI");
  ExpectOneLineError(Ariso("extract synth:sphere:10 --band 0.7:0.2"), "empty");
  ExpectOneLineError(Ariso("extract synth:sphere:10 --max-box 6"), "power of two");
  ExpectOneLineError(Ariso("extract synth:sphere:10 --roi 0,0,0:20,5,5"), "region of interest");
  ExpectOneLineError(Ariso("extract synth:sphere:10 --roi 0,0:5,5"), "3 coordinates");
  ExpectOneLineError(Ariso("extract synth:sphere:10 --roi abc"), "--roi");
  ExpectOneLineError(Ariso("compare nosuch.ply other.ply"), "nosuch.ply");
}

// The move rules on ../shared/cases/noisy-sphere-96.nrrd at 30 with band
// 20:40 (its README): the paper's and the checked rule merge the noise into
// one sphere, the strict one keeps every full-resolution triangle; no
// vertex outside the band ends on the wrong side.
TEST(Cli, MoveRulesOnTheNoisySphere) {
  const std::string dir = testing::TempDir();
  const std::string sphere = testing::SharedDir() + "/cases/noisy-sphere-96.nrrd";
  std::map<std::string, std::string> triangles;
  for (const std::string rule : {"checked", "strict", "paper"}) {
    const auto r = Ariso("extract " + sphere + " --iso 30 --band 20:40 --move-rule " + rule + " --error --stats -");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    testing::WriteFile(dir + "/s.json", r.out);
    triangles[rule] = JsonQuery(dir + "/s.json", "d['triangles']");
    EXPECT_EQ(JsonQuery(dir + "/s.json", "[d['topology'][k] for k in ('boundary_edges', 'nonmanifold_edges')]"),
              "[0, 0]");
    EXPECT_EQ(JsonQuery(dir + "/s.json", "d['band_sides']['vertices'] > 600000, d['band_sides']['wrong']"), "True 0");
    EXPECT_EQ(JsonQuery(dir + "/s.json", "d['topology']['components']"), rule == "strict" ? "15" : "1") << rule;
  }
  EXPECT_EQ(triangles["strict"], "42168");  // full resolution (the case's README)
  EXPECT_EQ(triangles["checked"], triangles["paper"]);
  EXPECT_LT(std::stoi(triangles["checked"]), 42168 / 9);
  ExpectOneLineError(Ariso("extract synth:sphere:10 --move-rule loose"), "--move-rule");
}

// --max-error bounds the distance to the full-resolution surface, as --error
// measures it (checked exactly without band or cleanup, far_points.h), at
// the cost of triangles.
TEST(Cli, MaxErrorBoundsTheDistanceToFullResolution) {
  const std::string dir = testing::TempDir();
  for (const std::string field : {"synth:marschner-lobb:64", "synth:genus2:48"}) {
    int64_t previous = 0;
    for (const std::string bound : {"2", "1", "0.5"}) {
      const auto r = Ariso("extract " + field + " --max-error " + bound + " --error --stats -");
      ASSERT_EQ(r.exit_code, 0) << r.err;
      testing::WriteFile(dir + "/e.json", r.out);
      EXPECT_EQ(JsonQuery(dir + "/e.json",
                          "max(d['error'][k]['max'] for k in ('reference_to_mesh', "
                          "'mesh_to_reference')) <= " +
                              bound),
                "True")
          << field << " --max-error " << bound << ": " << JsonQuery(dir + "/e.json", "d['error']");
      const int64_t triangles = std::stoll(JsonQuery(dir + "/e.json", "d['triangles']"));
      EXPECT_GE(triangles, previous) << field << " --max-error " << bound;
      previous = triangles;
    }
  }
  ExpectOneLineError(Ariso("extract synth:sphere:10 --max-error -1"), "--max-error");
  ExpectOneLineError(Ariso("extract synth:sphere:10 --max-error nan"), "--max-error");
}

TEST(Cli, StatsToStdoutIsOneJsonObject) {
  const std::string dir = testing::TempDir();
  const auto r = Ariso("extract synth:sphere:20 --stats -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  testing::WriteFile(dir + "/s.json", r.out);
  EXPECT_EQ(JsonQuery(dir + "/s.json", "d['topology']['euler']"), "2");
}

TEST(Cli, SynthInfoAndConvertRoundTrip) {
  const std::string dir = testing::TempDir();
  ASSERT_EQ(Ariso("synth genus2 --dims 30,20,20 --out " + dir + "/g.nrrd").exit_code, 0);
  ASSERT_EQ(Ariso("convert " + dir + "/g.nrrd " + dir + "/g.exr").exit_code, 0);
  for (const char* f : {"/g.nrrd", "/g.exr"}) {
    const auto r = Ariso("info --json " + dir + f);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    testing::WriteFile(dir + "/i.json", r.out);
    EXPECT_EQ(JsonQuery(dir + "/i.json", "d['grid'], d['type'], d['dimension']"), "[30, 20, 20] float32 3") << f;
  }
  const auto list = Ariso("synth --list");
  EXPECT_EQ(list.exit_code, 0);
  EXPECT_NE(list.out.find("moving-spheres"), std::string::npos);
}

TEST(Cli, InfoReadsRawWithGivenLayout) {
  const std::string dir = testing::TempDir();
  std::string bytes;
  for (int i = 0; i < 2 * 3 * 4; ++i) bytes += static_cast<char>(i);
  testing::WriteFile(dir + "/v.raw", bytes);
  const auto r = Ariso("info --json --raw-dims 2,3,4 --raw-type uint8 " + dir + "/v.raw");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  testing::WriteFile(dir + "/i.json", r.out);
  EXPECT_EQ(JsonQuery(dir + "/i.json", "d['grid'], d['min'], d['max']"), "[2, 3, 4] 0 23");
}

TEST(Cli, BadArgumentsAndFilesFailWithOneLine) {
  const std::string dir = testing::TempDir();
  ExpectOneLineError(Ariso("extract"), "input");
  ExpectOneLineError(Ariso("extract synth:sphere --threads 0"), "threads");
  ExpectOneLineError(Ariso("extract " + dir + "/missing.nrrd --iso 1"), "missing.nrrd");
  ExpectOneLineError(Ariso("extract synth:sphere:10 --iso nan"), "finite");
  ExpectOneLineError(Ariso("extract synth:sphere:10 --out " + dir + "/x.xyz"), "x.xyz");
  ExpectOneLineError(Ariso("extract synth:moving-spheres:8 --out " + dir + "/x.ply"), "x.ply");
  ExpectOneLineError(Ariso("extract synth:nosuch"), "nosuch");
  ExpectOneLineError(Ariso("extract synth:sphere:10 --draco-bits 40"), "draco-bits");
  ExpectOneLineError(Ariso("frobnicate"), "frobnicate");
  testing::WriteFile(dir + "/bad.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 10 10 10\nencoding: raw\n\nxx");
  ExpectOneLineError(Ariso("extract " + dir + "/bad.nrrd --iso 0"), "bad.nrrd");
  ExpectOneLineError(Ariso("extract " + dir + "/bad.nrrd"), "--iso");
}

TEST(Cli, TimeSlicesA4DVolume) {
  const std::string dir = testing::TempDir();
  const auto r = Ariso("extract synth:moving-spheres:24,24,24,12 --iso 0.5 --time 5.5 --out " + dir +
                       "/s.ply --stats " + dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string s = dir + "/s.json";
  EXPECT_EQ(JsonQuery(s, "d['dimension'], d['time'], d['tetrahedra'] > 1000, d['triangles'] > 100"), "4 5.5 True True");
  EXPECT_EQ(JsonQuery(s,
                      "[d['topology'][k] for k in ('boundary_edges', 'border_boundary_edges', 'nonmanifold_edges', "
                      "'orientation_consistent', 'degenerate_simplices')], 'boundary_faces' in d['topology']"),
            "[0, 0, 0, True, 0] False");
  auto ply = ReadPly(dir + "/s.ply");
  ASSERT_TRUE(ply.ok()) << ply.status();
  EXPECT_EQ(std::to_string(ply->simplices.size()), JsonQuery(s, "d['triangles']"));
  EXPECT_EQ(std::to_string(ply->positions.size()), JsonQuery(s, "d['vertices']"));
}

TEST(Cli, TimeSequencesReuseOneExtraction) {
  const std::string dir = testing::TempDir();
  const auto r = Ariso("extract synth:moving-spheres:24,24,24,12 --iso 0.5 --times 0:11:2.5 --out " + dir +
                       "/f.drc --stats " + dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string s = dir + "/s.json";
  EXPECT_EQ(JsonQuery(s, "[x['time'] for x in d['slices']]"), "[0, 2.5, 5, 7.5, 10]");
  EXPECT_EQ(JsonQuery(s,
                      "all(x['topology']['boundary_edges'] == 0 and x['topology']['nonmanifold_edges'] == 0 "
                      "for x in d['slices']), d['seconds']['partition'] > 0, d['tetrahedra'] > 1000, " +
                          kStagesInTotal),
            "True True True True");
  for (int i = 0; i < 5; ++i) {
    const std::string file = dir + "/f_000" + std::to_string(i) + ".drc";
    EXPECT_EQ(JsonQuery(s, "d['slices'][" + std::to_string(i) + "]['file']"), file);
    auto mesh = DecodeDraco(testing::ReadFile(file));
    ASSERT_TRUE(mesh.ok()) << file << ": " << mesh.status();
    EXPECT_EQ(std::to_string(mesh->simplices.size()),
              JsonQuery(s, "d['slices'][" + std::to_string(i) + "]['triangles']"));
  }
  EXPECT_NE(r.err.find("5 slices"), std::string::npos) << r.err;
}

TEST(Cli, TetrahedraInTheCompactEncoding) {
  const std::string dir = testing::TempDir();
  const auto r = Ariso("extract synth:moving-spheres:16,16,16,6 --iso 0.5 --full --out " + dir + "/m.tet --stats " +
                       dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto mesh = DecodeTet(testing::ReadFile(dir + "/m.tet"));
  ASSERT_TRUE(mesh.ok()) << mesh.status();
  EXPECT_EQ(std::to_string(mesh->simplices.size()), JsonQuery(dir + "/s.json", "d['tetrahedra']"));
  EXPECT_EQ(mesh->grid_dims, (std::array<int64_t, 4>{16, 16, 16, 6}));
}

TEST(Cli, IntervalVolumeOfASphereShell) {
  // synth:sphere:32 is 0.75 - r on [-1, 1]^3, 15.5 voxels per unit: values
  // 0 .. 0.25 are the shell between radii 7.75 and 11.625 voxels.
  const std::string dir = testing::TempDir();
  const auto r = Ariso("interval synth:sphere:32 --isovalues 0,0.25 --out " + dir + "/iv.vtk --boundary " + dir +
                       "/b.ply --stats " + dir + "/s.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string s = dir + "/s.json";
  const double exact = 4.0 / 3.0 * 3.14159265358979 * (std::pow(11.625, 3) - std::pow(7.75, 3));
  EXPECT_EQ(JsonQuery(s, "d['dimension'], d['isovalues'], d['grid'], d['mode'], d['tetrahedra'] > 100"),
            "3 [0, 0.25] [32, 32, 32] adaptive True");
  // Coarse boxes on a small grid cut the spheres' curvature: within 3 % here
  // (2 % on a finer shell in interval_volume_test).
  EXPECT_NEAR(std::stod(JsonQuery(s, "d['interval_volume']")), exact, 0.03 * exact);
  EXPECT_EQ(JsonQuery(s,
                      "[d['topology'][k] for k in ('components', 'euler_per_component', 'boundary_edges', "
                      "'border_boundary_edges', 'nonmanifold_edges', 'orientation_consistent')]"),
            "[2, [2, 2], 0, 0, 0, True]");
  auto skin = ReadPly(dir + "/b.ply");
  ASSERT_TRUE(skin.ok()) << skin.status();
  EXPECT_EQ(std::to_string(skin->simplices.size()), JsonQuery(s, "d['triangles']"));
  EXPECT_EQ(testing::ReadFile(dir + "/iv.vtk").rfind("# vtk DataFile Version", 0), 0u);

  // --time: the surface between the two isovalues, a sphere.
  const auto m = Ariso("interval synth:sphere:32 --isovalues 0,0.25 --full --time 0.5 --out " + dir +
                       "/m.obj --stats " + dir + "/m.json");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(JsonQuery(dir + "/m.json",
                      "d['time'], d['topology']['components'], d['topology']['euler'], "
                      "d['topology']['boundary_edges']"),
            "0.5 1 2 0");
  EXPECT_TRUE(ReadObj(dir + "/m.obj").ok());
}

TEST(Cli, BadTimesAndIsovaluesFailWithOneLine) {
  const std::string dir = testing::TempDir();
  const std::string spheres = "extract synth:moving-spheres:12,12,12,5 --iso 0.5 ";
  ExpectOneLineError(Ariso("extract synth:sphere:10 --time 1"), "4D");
  ExpectOneLineError(Ariso(spheres + "--time 4.5"), "time range");
  ExpectOneLineError(Ariso(spheres + "--times 0:4:1"), "--out");
  ExpectOneLineError(Ariso(spheres + "--times 0:4 --out " + dir + "/x.ply"), "T0:T1:STEP");
  ExpectOneLineError(Ariso(spheres + "--times 0:4:0 --out " + dir + "/x.ply"), "STEP");
  ExpectOneLineError(Ariso(spheres + "--times 0:4:1 --time 1 --out " + dir + "/x.ply"), "time");
  ExpectOneLineError(Ariso(spheres + "--time 1 --out " + dir + "/x.tet"), "x.tet");
  ExpectOneLineError(Ariso("interval synth:moving-spheres:8 --isovalues 0,1"), "3D");
  ExpectOneLineError(Ariso("interval synth:sphere:10 --isovalues 0.2,0.1"), "increase");
  ExpectOneLineError(Ariso("interval synth:sphere:10 --isovalues 0.2"), "2 to 1024");
  ExpectOneLineError(Ariso("interval synth:sphere:10 --isovalues a,b"), "--isovalues");
  ExpectOneLineError(Ariso("interval synth:sphere:10"), "isovalues");
  ExpectOneLineError(Ariso("interval synth:sphere:10 --isovalues 0,0.2 --time 1.5"), "time range");
}

TEST(Cli, HelpExplainsEachCommand) {
  for (const char* cmd : {"", " info", " synth", " convert", " extract", " interval", " compare"}) {
    const auto r = Ariso(std::string(cmd) + " --help");
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << cmd;
  }
}

}  // namespace
}  // namespace ariso
