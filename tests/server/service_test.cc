// ariso-server and ariso-client as real processes on loopback: meshes,
// errors, caches, single flight, cancellation, limits, TLS and tokens.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <future>
#include <set>
#include <thread>

#include <grpcpp/generic/generic_stub.h>

#include "absl/strings/str_cat.h"
#include "ariso/meshes/draco_codec.h"
#include "ariso/meshes/mesh_io.h"
#include "ariso/meshes/tet_codec.h"
#include "mesh_fixtures.h"
#include "server_process.h"
#include "test_util.h"

namespace ariso {
namespace {

namespace v1 = ariso::v1;
using testing::JsonQuery;
using testing::ServerProcess;

std::string Catalog(const std::string& extra = "") {
  const std::string dir = testing::TempDir();
  const std::string path = dir + "/catalog.toml";
  testing::WriteFile(path, absl::StrCat(R"([[volume]]
id = "head"
path = ")",
                                        testing::SharedData("ct_head_headsq.nrrd"), R"("
isovalue = 1150
[[volume]]
id = "neghip"
path = ")",
                                        testing::SharedData("neghip.nrrd"), R"("
isovalue = 64
[[volume]]
id = "fmri"
path = ")",
                                        testing::SharedData("fmri4d_nibabel_example4d.nrrd"), R"("
isovalue = 250
[[volume]]
id = "embryo"
path = ")",
                                        testing::SharedData("embryo.nrrd"), R"("
isovalue = 60
)",
                                        extra));
  return path;
}

testing::CommandResult Client(const ServerProcess& server, const std::string& args) {
  return testing::Run(std::string(ARISO_CLIENT) + " --server " + server.address() + " " + args);
}

v1::ServerStats Stats(v1::IsosurfaceService::Stub& stub) {
  grpc::ClientContext context;
  v1::ServerStats stats;
  EXPECT_TRUE(stub.GetStats(&context, {}, &stats).ok());
  return stats;
}

const v1::CacheStats& CacheOf(const v1::ServerStats& s, const std::string& name) {
  for (const auto& c : s.caches()) {
    if (c.name() == name) return c;
  }
  static v1::CacheStats none;
  ADD_FAILURE() << "no cache " << name;
  return none;
}

bool Answers(v1::IsosurfaceService::Stub& stub) {
  grpc::ClientContext context;
  v1::ListVolumesResponse r;
  return stub.ListVolumes(&context, {}, &r).ok() && r.volumes_size() > 0;
}

v1::ExtractRequest Request(const std::string& id, double iso) {
  v1::ExtractRequest r;
  r.set_volume_id(id);
  r.set_isovalue(iso);
  return r;
}

class Service : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_ = new ServerProcess("--catalog " + Catalog() + " --max-inflight 32"); }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
  }
  void SetUp() override { ASSERT_TRUE(server_->ok()) << server_->log(); }
  static ServerProcess* server_;
};
ServerProcess* Service::server_ = nullptr;

TEST_F(Service, ListsAndDescribesItsVolumes) {
  const auto list = Client(*server_, "list");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  for (const char* id : {"head", "neghip", "fmri", "embryo"}) EXPECT_NE(list.out.find(id), std::string::npos);
  const std::string info = testing::TempDir() + "/info.json";
  const auto r = Client(*server_, "info fmri");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  testing::WriteFile(info, r.out);
  EXPECT_EQ(JsonQuery(info, "d['id'], d['dimension'], d['grid'], d['type'], d['default_isovalue']"),
            "fmri 4 [128, 96, 24, 2] int16 250");
  // The histogram counts every finite sample; the smallest is in the first
  // bin, the largest in the last.
  EXPECT_EQ(JsonQuery(info,
                      "len(d['histogram']), sum(d['histogram']) == math.prod(d['grid']) - d['non_finite'], "
                      "d['histogram'][0] > 0, d['histogram'][-1] > 0"),
            "128 True True True");
  // ariso info --json describes the same volume with the same keys and values
  // (but the file's path, and what the catalog adds).
  const std::string local = testing::TempDir() + "/local_info.json";
  const auto l =
      testing::Run(absl::StrCat(ARISO_CLI, " info --json ", testing::SharedData("fmri4d_nibabel_example4d.nrrd")));
  ASSERT_EQ(l.exit_code, 0) << l.err;
  testing::WriteFile(local, l.out);
  const std::string shared =
      "{k: v for k, v in d.items() if k not in ('input', 'id', 'description', 'default_isovalue', 'histogram')}";
  EXPECT_EQ(JsonQuery(info, shared), JsonQuery(local, shared));
  EXPECT_EQ(JsonQuery(info, "sorted(" + shared + ")"),
            "['bytes', 'dimension', 'grid', 'max', 'min', 'non_finite', 'origin', 'spacing', 'type']");
}

// The client's mesh equals the header's counts, the independent Draco
// decoder's, and a local `ariso extract` of the same request.
TEST_F(Service, MeshesMatchTheHeaderTheDecoderAndALocalExtraction) {
  struct Case {
    std::string id, file, args;
  };
  const std::vector<Case> cases = {
      {"head", "ct_head_headsq.nrrd", "--iso 1150"},
      {"head", "ct_head_headsq.nrrd", "--iso 1150 --full"},
      {"head", "ct_head_headsq.nrrd", "--iso 1150 --band 1100:1200 --min-component 100"},
      {"neghip", "neghip.nrrd", "--iso 64 --max-box 4 --roi 10,10,10:40,40,40"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.id + " " + c.args);
    const std::string dir = testing::TempDir();
    const auto remote = Client(
        *server_, absl::StrCat("extract ", c.id, " ", c.args, " --out ", dir, "/m.drc --stats ", dir, "/remote.json"));
    ASSERT_EQ(remote.exit_code, 0) << remote.err;
    const auto local = testing::Run(absl::StrCat(ARISO_CLI, " extract ", testing::SharedData(c.file), " ", c.args,
                                                 " --stats ", dir, "/local.json"));
    ASSERT_EQ(local.exit_code, 0) << local.err;
    const std::string counts = "d['mode'], d['vertices'], d['triangles'], d['topology']['euler_per_component']";
    EXPECT_EQ(JsonQuery(dir + "/remote.json", counts), JsonQuery(dir + "/local.json", counts));
    EXPECT_EQ(JsonQuery(dir + "/remote.json", "d['topology']['boundary_edges'], d['topology']['nonmanifold_edges']"),
              "0 0");
    const std::string bytes = testing::ReadFile(dir + "/m.drc");
    EXPECT_EQ(JsonQuery(dir + "/remote.json", "d['bytes']"), std::to_string(bytes.size()));
    auto decoded = DecodeDraco(bytes);
    ASSERT_OK(decoded);
    EXPECT_EQ(JsonQuery(dir + "/remote.json", "d['triangles']"), std::to_string(decoded->simplices.size()));
    // Draco's own decoder agrees.
    const auto d = testing::Run(absl::StrCat("draco_decoder -i ", dir, "/m.drc -o ", dir, "/m.ply"));
    ASSERT_EQ(d.exit_code, 0) << d.err;
    const std::string ply = testing::ReadFile(dir + "/m.ply");
    EXPECT_NE(ply.find(absl::StrCat("element face ", decoded->simplices.size(), "\n")), std::string::npos);
    // No two points share a position (draco_codec.h): welding by position
    // keeps every one.
    EXPECT_EQ(JsonQuery(dir + "/remote.json", "d['draco']['shared']"), "0");
    std::set<Point<3>> distinct(decoded->positions.begin(), decoded->positions.end());
    EXPECT_EQ(distinct.size(), decoded->positions.size());
  }
}

TEST_F(Service, FourDVolumesGiveClosedTetrahedralMeshes) {
  const std::string dir = testing::TempDir();
  const auto remote = Client(*server_, absl::StrCat("extract fmri --out ", dir, "/m.vtk --stats ", dir, "/r.json"));
  ASSERT_EQ(remote.exit_code, 0) << remote.err;
  const auto local =
      testing::Run(absl::StrCat(ARISO_CLI, " extract ", testing::SharedData("fmri4d_nibabel_example4d.nrrd"),
                                " --iso 250 --stats ", dir, "/l.json"));
  ASSERT_EQ(local.exit_code, 0) << local.err;
  EXPECT_EQ(JsonQuery(dir + "/r.json", "d['dimension'], d['tetrahedra'] > 0"), "4 True");
  EXPECT_EQ(JsonQuery(dir + "/r.json", "d['tetrahedra'], d['vertices']"),
            JsonQuery(dir + "/l.json", "d['tetrahedra'], d['vertices']"));
  EXPECT_EQ(JsonQuery(dir + "/r.json", "d['topology']['boundary_faces'], d['topology']['nonmanifold_faces']"), "0 0");
  EXPECT_EQ(testing::ReadFile(dir + "/m.vtk").rfind("# vtk DataFile Version", 0), 0u);
}

TEST_F(Service, SlicesAndIntervalVolumesComeFromCachedTetrahedra) {
  const std::string dir = testing::TempDir();
  const std::string fmri = testing::SharedData("fmri4d_nibabel_example4d.nrrd");
  const std::string head = testing::SharedData("ct_head_headsq.nrrd");
  // A slice (isovalue 260: no other test asks for it) equals the local one.
  const auto first = Client(
      *server_, absl::StrCat("extract fmri --iso 260 --time 0.5 --out ", dir, "/s.ply --stats ", dir, "/r1.json"));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const auto local =
      testing::Run(absl::StrCat(ARISO_CLI, " extract ", fmri, " --iso 260 --time 0.5 --stats ", dir, "/l1.json"));
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const std::string counts =
      "d['time'], d['vertices'], d['triangles'], d['tetrahedra'], "
      "d['topology']['euler_per_component'], d['topology']['nonmanifold_edges']";
  EXPECT_EQ(JsonQuery(dir + "/r1.json", counts), JsonQuery(dir + "/l1.json", counts));
  EXPECT_EQ(
      JsonQuery(dir + "/r1.json", "d['cache']['tetrahedra'], d['cache']['partition'], d['topology']['boundary_edges']"),
      "miss miss 0");
  auto ply = ReadPly(dir + "/s.ply");
  ASSERT_OK(ply);
  EXPECT_EQ(JsonQuery(dir + "/r1.json", "d['triangles']"), std::to_string(ply->simplices.size()));
  // Another time only slices the cached tetrahedra; so does the
  // tetrahedral mesh itself, sent in the .tet encoding.
  const auto second = Client(*server_, absl::StrCat("extract fmri --iso 260 --time 0.75 --stats ", dir, "/r2.json"));
  ASSERT_EQ(second.exit_code, 0) << second.err;
  EXPECT_EQ(JsonQuery(dir + "/r2.json",
                      "d['cache']['tetrahedra'], d['cache']['mesh'], d['cache']['partition'], "
                      "'conform' in d['seconds'], d['seconds']['slice'] > 0, "
                      "sum(v for k, v in d['seconds'].items() if k != 'total') <= d['seconds']['total']"),
            "hit miss unused False True True");
  const auto tets =
      Client(*server_, absl::StrCat("extract fmri --iso 260 --out ", dir, "/m.tet --stats ", dir, "/r3.json"));
  ASSERT_EQ(tets.exit_code, 0) << tets.err;
  EXPECT_EQ(JsonQuery(dir + "/r3.json",
                      "d['cache']['tetrahedra'], d['tetrahedra'] == " + JsonQuery(dir + "/l1.json", "d['tetrahedra']")),
            "hit True");
  auto decoded = DecodeTet(testing::ReadFile(dir + "/m.tet"));
  ASSERT_OK(decoded);
  EXPECT_EQ(JsonQuery(dir + "/r3.json", "d['tetrahedra'], d['bytes']"),
            absl::StrCat(decoded->simplices.size(), " ", testing::ReadFile(dir + "/m.tet").size()));

  // An interval volume of a 3D volume equals the local one, and so does its
  // morphing surface.
  const auto iv = Client(
      *server_, absl::StrCat("extract head --isovalues 500,1150 --out ", dir, "/iv.vtk --stats ", dir, "/i.json"));
  ASSERT_EQ(iv.exit_code, 0) << iv.err;
  const auto iv_local =
      testing::Run(absl::StrCat(ARISO_CLI, " interval ", head, " --isovalues 500,1150 --stats ", dir, "/li.json"));
  ASSERT_EQ(iv_local.exit_code, 0) << iv_local.err;
  const std::string volume = "d['dimension'], d['isovalues'], d['tetrahedra'], round(d['interval_volume'], 3)";
  EXPECT_EQ(JsonQuery(dir + "/i.json", volume), JsonQuery(dir + "/li.json", volume));
  EXPECT_EQ(JsonQuery(dir + "/i.json", "d['cache']['tetrahedra'], d['topology']['boundary_faces']"), "miss 0");
  EXPECT_EQ(testing::ReadFile(dir + "/iv.vtk").rfind("# vtk DataFile Version", 0), 0u);
  const auto morph =
      Client(*server_, absl::StrCat("extract head --isovalues 500,1150 --time 0.5 --stats ", dir, "/mo.json"));
  ASSERT_EQ(morph.exit_code, 0) << morph.err;
  const auto morph_local = testing::Run(
      absl::StrCat(ARISO_CLI, " interval ", head, " --isovalues 500,1150 --time 0.5 --stats ", dir, "/lmo.json"));
  ASSERT_EQ(morph_local.exit_code, 0) << morph_local.err;
  EXPECT_EQ(JsonQuery(dir + "/mo.json", "d['triangles'], d['topology']['euler_per_component']"),
            JsonQuery(dir + "/lmo.json", "d['triangles'], d['topology']['euler_per_component']"));
  EXPECT_EQ(JsonQuery(dir + "/mo.json", "d['cache']['tetrahedra']"), "hit");
  // Its boundary surface too (the local stats describe the boundary), as
  // Draco that Debian's decoder reads back whole.
  const auto bound = Client(*server_, absl::StrCat("extract head --isovalues 500,1150 --boundary --out ", dir,
                                                   "/b.drc --stats ", dir, "/b.json"));
  ASSERT_EQ(bound.exit_code, 0) << bound.err;
  const std::string surface =
      "d['vertices'], d['triangles'], d['topology']['euler_per_component'], d['topology']['boundary_edges']";
  EXPECT_EQ(JsonQuery(dir + "/b.json", surface), JsonQuery(dir + "/li.json", surface));
  EXPECT_EQ(JsonQuery(dir + "/b.json", "d['cache']['tetrahedra'], d['tetrahedra'] > 0"), "hit True");
  const auto decoded_boundary = testing::Run(absl::StrCat("draco_decoder -i ", dir, "/b.drc -o ", dir, "/b.ply"));
  ASSERT_EQ(decoded_boundary.exit_code, 0) << decoded_boundary.err;
  EXPECT_NE(testing::ReadFile(dir + "/b.ply")
                .find(absl::StrCat("element face ", JsonQuery(dir + "/b.json", "d['triangles']"), "\n")),
            std::string::npos);
}

TEST_F(Service, ProgressComesBeforeTheHeaderWhenAsked) {
  auto connection = client::Client::Connect([&] {
    client::Connection c;
    c.server = server_->address();
    return c;
  }());
  ASSERT_OK(connection);
  v1::ExtractRequest r = Request("embryo", 59.5);  // used by no other test: computed
  r.mutable_band()->set_lo(58);
  r.mutable_band()->set_hi(61);
  r.set_progress(true);
  std::vector<v1::Progress> seen;
  const client::Received got = connection->Extract(r, [&](const v1::Progress& p) { seen.push_back(p); });
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  EXPECT_GT(got.header.triangles(), 0);
  std::set<std::string> stages;
  for (const v1::Progress& p : seen) {
    stages.insert(p.stage());
    EXPECT_GE(p.fraction(), 0.0);
    EXPECT_LE(p.fraction(), 1.0);
  }
  for (const char* stage : {"partition", "conform", "extract"}) EXPECT_TRUE(stages.contains(stage)) << stage;
  // Without asking, and from the mesh cache, none.
  seen.clear();
  r.set_progress(false);
  EXPECT_TRUE(connection->Extract(r, [&](const v1::Progress& p) { seen.push_back(p); }).status.ok());
  r.set_progress(true);
  EXPECT_TRUE(connection->Extract(r, [&](const v1::Progress& p) { seen.push_back(p); }).status.ok());
  EXPECT_TRUE(seen.empty());
}

TEST_F(Service, LargeMeshesStreamInChunksOfAtMostOneMiB) {
  auto stub = server_->Stub();
  v1::ExtractRequest r = Request("embryo", 60);
  r.set_full(true);
  r.set_draco_position_bits(20);
  const auto result = server_->Extract(r);
  ASSERT_TRUE(result.status.ok()) << result.status.error_message();
  EXPECT_GT(result.chunks, 1);
  EXPECT_LE(result.largest_chunk, size_t{1} << 20);
  EXPECT_EQ(result.bytes.size(), result.header.bytes());
  auto decoded = DecodeDraco(result.bytes);
  ASSERT_OK(decoded);
  EXPECT_EQ(static_cast<int64_t>(decoded->simplices.size()), result.header.triangles());
}

// A mesh in Draco parts: the header's sizes split the bytes into streams
// that weld to exactly the one-stream mesh of the same request, and every
// part ends with a chunk (a client can decode it at once); ariso-client
// writes the welded mesh, and refuses to write parts as one .drc.
TEST_F(Service, DracoPartsWeldToTheOneStreamMesh) {
  v1::ExtractRequest r = Request("embryo", 60);
  r.set_full(true);
  const auto one = server_->Extract(r);
  r.set_draco_parts(4);
  const auto four = server_->Extract(r);
  ASSERT_TRUE(one.status.ok()) << one.status.error_message();
  ASSERT_TRUE(four.status.ok()) << four.status.error_message();
  ASSERT_EQ(one.header.part_bytes_size(), 1);
  EXPECT_EQ(one.header.part_bytes(0), one.bytes.size());
  ASSERT_EQ(four.header.part_bytes_size(), 4) << four.header.triangles() << " triangles";
  uint64_t sum = 0;
  for (uint64_t b : four.header.part_bytes()) {
    sum += b;
    EXPECT_TRUE(std::find(four.chunk_ends.begin(), four.chunk_ends.end(), sum) != four.chunk_ends.end())
        << "no chunk ends with the part that ends at " << sum;
  }
  EXPECT_EQ(sum, four.bytes.size());
  EXPECT_EQ(four.header.bytes(), four.bytes.size());
  auto a = DecodeDraco(one.bytes);
  auto b = DecodeDracoParts(four.bytes, {four.header.part_bytes().begin(), four.header.part_bytes().end()});
  ASSERT_OK(a);
  ASSERT_OK(b);
  // Welding also joins the points Draco split where a triangle fan is not one.
  const size_t distinct = std::set<Point<3>>(a->positions.begin(), a->positions.end()).size();
  EXPECT_EQ(b->positions.size(), distinct);
  EXPECT_EQ(static_cast<int64_t>(b->simplices.size()), four.header.triangles());
  EXPECT_EQ(testing::TrianglesByPosition(*b), testing::TrianglesByPosition(*a));

  const std::string dir = testing::TempDir();
  const std::string args = "extract embryo --iso 60 --full --draco-parts 4 --out ";
  ASSERT_EQ(Client(*server_, args + dir + "/m.ply").exit_code, 0);
  auto ply = ReadPly(dir + "/m.ply");
  ASSERT_OK(ply);
  EXPECT_EQ(ply->positions.size(), distinct);
  EXPECT_EQ(testing::TrianglesByPosition(*ply), testing::TrianglesByPosition(*a));
  const auto drc = Client(*server_, args + dir + "/m.drc");
  EXPECT_NE(drc.exit_code, 0);
  EXPECT_NE(drc.err.find("a .drc file holds one"), std::string::npos) << drc.err;
}

TEST_F(Service, BadRequestsGetTheirStatusAndTheServerKeepsServing) {
  auto stub = server_->Stub();
  auto with = [](v1::ExtractRequest r, auto change) {
    change(r);
    return r;
  };
  const v1::ExtractRequest head = Request("head", 1150);
  const std::vector<std::tuple<std::string, v1::ExtractRequest, grpc::StatusCode>> cases = {
      {"unknown volume", Request("nope", 1), grpc::StatusCode::NOT_FOUND},
      {"malformed volume id", Request(std::string(100000, 'x') + "\n", 1), grpc::StatusCode::INVALID_ARGUMENT},
      {"NaN isovalue", Request("head", std::nan("")), grpc::StatusCode::INVALID_ARGUMENT},
      {"infinite isovalue", Request("head", INFINITY), grpc::StatusCode::INVALID_ARGUMENT},
      {"isovalue outside band",
       with(head,
            [](auto& r) {
              r.mutable_band()->set_lo(1200);
              r.mutable_band()->set_hi(1300);
            }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"empty band",
       with(head,
            [](auto& r) {
              r.mutable_band()->set_lo(1200);
              r.mutable_band()->set_hi(1100);
            }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"NaN band",
       with(head,
            [](auto& r) {
              r.mutable_band()->set_lo(std::nan(""));
              r.mutable_band()->set_hi(1200);
            }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"empty roi", with(head, [](auto& r) { r.mutable_roi(); }), grpc::StatusCode::INVALID_ARGUMENT},
      {"roi without volume",
       with(head,
            [](auto& r) {
              for (int v : {5, 5, 5}) r.mutable_roi()->add_lo(v);
              for (int v : {5, 9, 9}) r.mutable_roi()->add_hi(v);
            }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"roi outside the grid",
       with(head,
            [](auto& r) {
              for (int v : {0, 0, 0}) r.mutable_roi()->add_lo(v);
              for (int v : {10, 10, 93}) r.mutable_roi()->add_hi(v);
            }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"roi of the wrong dimension",
       with(head,
            [](auto& r) {
              for (int v : {0, 0, 0, 0}) r.mutable_roi()->add_lo(v);
              for (int v : {1, 1, 1, 1}) r.mutable_roi()->add_hi(v);
            }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"max box not a power of two", with(head, [](auto& r) { r.set_max_box(12); }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"huge max box", with(head, [](auto& r) { r.set_max_box(1u << 30); }), grpc::StatusCode::INVALID_ARGUMENT},
      {"huge ratio", with(head, [](auto& r) { r.set_ratio(1u << 30); }), grpc::StatusCode::INVALID_ARGUMENT},
      {"huge cleanup", with(head, [](auto& r) { r.set_min_component(uint64_t{1} << 50); }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"negative max error", with(head, [](auto& r) { r.set_max_error(-1); }), grpc::StatusCode::INVALID_ARGUMENT},
      {"NaN max error", with(head, [](auto& r) { r.set_max_error(std::nan("")); }), grpc::StatusCode::INVALID_ARGUMENT},
      {"unknown move rule", with(head, [](auto& r) { r.set_move_rule(static_cast<v1::MoveRule>(9)); }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"draco bits", with(head, [](auto& r) { r.set_draco_position_bits(31); }), grpc::StatusCode::INVALID_ARGUMENT},
      {"draco speed", with(head, [](auto& r) { r.set_draco_speed(11); }), grpc::StatusCode::INVALID_ARGUMENT},
      {"draco parts", with(head, [](auto& r) { r.set_draco_parts(17); }), grpc::StatusCode::INVALID_ARGUMENT},
      {"glb in parts",
       with(head,
            [](auto& r) {
              r.set_glb(true);
              r.set_draco_parts(2);
            }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"band with full",
       with(head,
            [](auto& r) {
              r.set_full(true);
              r.mutable_band()->set_lo(1100);
              r.mutable_band()->set_hi(1200);
            }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"time on 3D", with(head, [](auto& r) { r.set_time(0.5); }), grpc::StatusCode::INVALID_ARGUMENT},
      {"time outside the steps", with(Request("fmri", 250), [](auto& r) { r.set_time(1.5); }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"interval isovalues decreasing",
       with(head,
            [](auto& r) {
              r.add_interval_isovalues(2);
              r.add_interval_isovalues(1);
            }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"interval of one isovalue", with(head, [](auto& r) { r.add_interval_isovalues(2); }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"interval time beyond the layers",
       with(head,
            [](auto& r) {
              r.add_interval_isovalues(500);
              r.add_interval_isovalues(1150);
              r.set_time(1.5);
            }),
       grpc::StatusCode::INVALID_ARGUMENT},
      {"interval on 4D",
       with(Request("fmri", 250),
            [](auto& r) {
              r.add_interval_isovalues(1);
              r.add_interval_isovalues(2);
            }),
       grpc::StatusCode::INVALID_ARGUMENT},
  };
  for (const auto& [name, request, code] : cases) {
    SCOPED_TRACE(name);
    const auto result = server_->Extract(request);
    EXPECT_EQ(result.status.error_code(), code) << result.status.error_message();
    EXPECT_FALSE(result.status.error_message().empty());
    EXPECT_EQ(result.header.ByteSizeLong(), 0u);
    EXPECT_TRUE(Answers(*stub));
  }
  // The client names the status and exits non-zero.
  const auto r = Client(*server_, "extract nope --iso 1");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "ariso-client: NOT_FOUND: no volume 'nope' on this server\n");
  const auto p = Client(*server_, "prepare head --band 1200:1100");
  EXPECT_EQ(p.exit_code, 2);  // refused before sending
  for (const char* bad : {"extract head --max-box -3", "extract", "frobnicate", "extract head --draco-bits 40"}) {
    const auto b = Client(*server_, bad);
    EXPECT_EQ(b.exit_code, 2) << bad;
    EXPECT_EQ(b.err.rfind("ariso-client: ", 0), 0u) << b.err;
    EXPECT_EQ(std::count(b.err.begin(), b.err.end(), '\n'), 1) << b.err;
  }
  grpc::ClientContext context;
  v1::PrepareRequest prepare;
  prepare.set_volume_id("head");
  prepare.mutable_band()->set_lo(1200);
  prepare.mutable_band()->set_hi(1100);
  v1::PrepareResponse response;
  EXPECT_EQ(stub->Prepare(&context, prepare, &response).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(Answers(*stub));
}

TEST_F(Service, ANewIsovalueInACachedBandSkipsFlagsAndPartition) {
  auto stub = server_->Stub();
  v1::ExtractRequest r = Request("neghip", 64);
  r.mutable_band()->set_lo(50);
  r.mutable_band()->set_hi(80);
  const auto cold = server_->Extract(r);
  ASSERT_TRUE(cold.status.ok()) << cold.status.error_message();
  EXPECT_EQ(cold.header.cache().flags(), v1::CACHE_RESULT_MISS);
  EXPECT_EQ(cold.header.cache().partition(), v1::CACHE_RESULT_MISS);
  EXPECT_EQ(cold.header.cache().mesh(), v1::CACHE_RESULT_MISS);
  const v1::ServerStats before = Stats(*stub);

  r.set_isovalue(72);
  const auto warm = server_->Extract(r);
  ASSERT_TRUE(warm.status.ok()) << warm.status.error_message();
  EXPECT_EQ(warm.header.cache().flags(), v1::CACHE_RESULT_HIT);
  EXPECT_EQ(warm.header.cache().partition(), v1::CACHE_RESULT_HIT);
  EXPECT_EQ(warm.header.cache().mesh(), v1::CACHE_RESULT_MISS);
  EXPECT_NE(warm.header.triangles(), cold.header.triangles());
  for (const auto& stage : warm.header.seconds()) {
    EXPECT_NE(stage.stage(), "partition");
    EXPECT_NE(stage.stage(), "conform");
    EXPECT_NE(stage.stage(), "flags");
  }
  const v1::ServerStats after = Stats(*stub);
  EXPECT_EQ(CacheOf(after, "partition").computed(), CacheOf(before, "partition").computed());
  EXPECT_EQ(CacheOf(after, "flags").computed(), CacheOf(before, "flags").computed());
  EXPECT_EQ(CacheOf(after, "mesh").computed(), CacheOf(before, "mesh").computed() + 1);

  const auto again = server_->Extract(r);
  ASSERT_TRUE(again.status.ok());
  EXPECT_EQ(again.header.cache().mesh(), v1::CACHE_RESULT_HIT);
  EXPECT_EQ(again.bytes, warm.bytes);
  EXPECT_EQ(CacheOf(Stats(*stub), "mesh").computed(), CacheOf(after, "mesh").computed());

  // Prepare of the same band finds it; of a new band computes it.
  grpc::ClientContext context;
  v1::PrepareRequest prepare;
  prepare.set_volume_id("neghip");
  *prepare.mutable_band() = r.band();
  v1::PrepareResponse prepared;
  ASSERT_TRUE(stub->Prepare(&context, prepare, &prepared).ok());
  EXPECT_EQ(prepared.cache().partition(), v1::CACHE_RESULT_HIT);
  EXPECT_GT(prepared.partition_bytes(), 0u);
}

TEST_F(Service, TheMoveRuleIsPartOfThePartitionKey) {
  v1::ExtractRequest r = Request("neghip", 64.5);
  r.mutable_band()->set_lo(54);
  r.mutable_band()->set_hi(74);
  const auto checked = server_->Extract(r);
  ASSERT_TRUE(checked.status.ok()) << checked.status.error_message();
  r.set_move_rule(v1::MOVE_RULE_STRICT);
  const auto strict = server_->Extract(r);
  ASSERT_TRUE(strict.status.ok()) << strict.status.error_message();
  EXPECT_EQ(strict.header.cache().flags(), v1::CACHE_RESULT_HIT);
  EXPECT_EQ(strict.header.cache().partition(), v1::CACHE_RESULT_MISS);
  EXPECT_GT(strict.header.triangles(), checked.header.triangles());
  r.set_move_rule(static_cast<v1::MoveRule>(7));
  EXPECT_EQ(server_->Extract(r).status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
}

TEST_F(Service, ConcurrentIdenticalColdRequestsComputeOnce) {
  auto stub = server_->Stub();
  const v1::ServerStats before = Stats(*stub);
  v1::ExtractRequest r = Request("neghip", 101.5);  // used by no other test
  std::vector<std::future<client::Received>> calls;
  for (int i = 0; i < 16; ++i) {
    calls.push_back(std::async(std::launch::async, [&] { return server_->Extract(r); }));
  }
  std::string bytes;
  for (auto& c : calls) {
    const auto result = c.get();
    ASSERT_TRUE(result.status.ok()) << result.status.error_message();
    if (bytes.empty()) bytes = result.bytes;
    EXPECT_EQ(result.bytes, bytes);
  }
  const v1::ServerStats after = Stats(*stub);
  for (const char* cache : {"flags", "partition", "mesh"}) {
    EXPECT_EQ(CacheOf(after, cache).computed(), CacheOf(before, cache).computed() + 1) << cache;
  }
}

TEST(ServiceLimits, CancelledExtractionFreesTheWorkerAndKeepsNoPartialEntry) {
  ServerProcess server("--catalog " + Catalog() + " --max-inflight 1 --queue 0");
  ASSERT_TRUE(server.ok()) << server.log();
  auto stub = server.Stub();
  // embryo's cold adaptive extraction takes seconds.
  std::atomic<bool> done = false;
  auto slow = std::async(std::launch::async, [&] {
    auto result = server.Extract(Request("embryo", 60), /*timeout_seconds=*/1.5);
    done = true;
    return result;
  });
  // While it runs, a second request is refused (max-inflight 1).
  while (!done && Stats(*stub).inflight() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const auto busy = server.Extract(Request("head", 1150));
  EXPECT_EQ(busy.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << busy.status.error_message();
  EXPECT_NE(busy.status.error_message().find("--max-inflight"), std::string::npos);

  const auto cancelled = slow.get();
  ASSERT_EQ(cancelled.status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << cancelled.status.error_message();
  const auto at = std::chrono::steady_clock::now();
  while (Stats(*stub).inflight() != 0 && std::chrono::steady_clock::now() - at < std::chrono::seconds(10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const double freed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - at).count();
  std::printf("worker freed %.0f ms after the deadline\n", freed_ms);
  ::testing::Test::RecordProperty("freed_ms", static_cast<int>(freed_ms));
  EXPECT_LT(freed_ms, 2000);  // generous on a shared machine; the benchmark measures it
  const v1::ServerStats stats = Stats(*stub);
  EXPECT_EQ(stats.rejected_busy(), 1u);
  EXPECT_EQ(stats.cancelled_requests(), 0u);  // a deadline is not a cancellation
  EXPECT_EQ(CacheOf(stats, "partition").entries(), 0u);
  EXPECT_EQ(CacheOf(stats, "partition").computed(), 0u);
  EXPECT_EQ(CacheOf(stats, "mesh").entries(), 0u);
  // The next request is served.
  v1::ExtractRequest next = Request("head", 1150);
  next.set_full(true);
  const auto served = server.Extract(next, 30);
  EXPECT_TRUE(served.status.ok()) << served.status.error_message();
  EXPECT_GT(served.header.triangles(), 0);
}

// A viewer cancels the requests a newer one supersedes: the server stops
// the work and counts them.
TEST(ServiceLimits, AClientCancelledExtractionStopsAndIsCounted) {
  ServerProcess server("--catalog " + Catalog());
  ASSERT_TRUE(server.ok()) << server.log();
  auto stub = server.Stub();
  grpc::ClientContext context;
  v1::ExtractRequest request = Request("embryo", 60);  // seconds cold
  request.set_progress(true);
  auto reader = stub->Extract(&context, request);
  v1::ExtractResponse first;
  ASSERT_TRUE(reader->Read(&first));  // the first progress message: the work has started
  EXPECT_TRUE(first.has_progress());
  context.TryCancel();
  v1::ExtractResponse rest;
  while (reader->Read(&rest)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::CANCELLED);
  const auto at = std::chrono::steady_clock::now();
  while (Stats(*stub).inflight() != 0 && std::chrono::steady_clock::now() - at < std::chrono::seconds(10)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const v1::ServerStats stats = Stats(*stub);
  EXPECT_EQ(stats.cancelled_requests(), 1u);
  EXPECT_EQ(CacheOf(stats, "mesh").entries(), 0u);
}

TEST(ServiceLimits, AResultLargerThanTheBudgetIsRefused) {
  ServerProcess server("--catalog " + Catalog() + " --cache-mb 1");
  ASSERT_TRUE(server.ok()) << server.log();
  auto stub = server.Stub();
  const auto big = server.Extract(Request("embryo", 60));
  EXPECT_EQ(big.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << big.status.error_message();
  EXPECT_NE(big.status.error_message().find("--cache-mb"), std::string::npos);
  v1::ExtractRequest lift = Request("head", 0);
  for (int i = 0; i < 16; ++i) lift.add_interval_isovalues(500 + 10 * i);  // 24 MiB of lift
  const auto lifted = server.Extract(lift);
  EXPECT_EQ(lifted.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << lifted.status.error_message();
  EXPECT_NE(lifted.status.error_message().find("lift"), std::string::npos) << lifted.status.error_message();
  v1::ExtractRequest small = Request("head", 1150);
  small.set_full(true);
  const auto ok = server.Extract(small);
  EXPECT_TRUE(ok.status.ok()) << ok.status.error_message();
  EXPECT_LE(Stats(*stub).cache_used_bytes(), size_t{1} << 20);
}

TEST(ServiceStart, ServesTheVolumesThatLoadAndRefusesWhenNoneDo) {
  const std::string dir = testing::TempDir();
  testing::WriteFile(dir + "/bad.nrrd", "NRRD0004\ngarbage\n");
  testing::WriteFile(dir + "/some.toml",
                     "[[volume]]\nid = \"bad\"\npath = \"bad.nrrd\"\n"
                     "[[volume]]\nid = \"torus\"\npath = \"synth:torus:24\"\n");
  {
    ServerProcess server("--catalog " + dir + "/some.toml");
    ASSERT_TRUE(server.ok()) << server.log();
    EXPECT_NE(server.log().find("volume 'bad' failed to load"), std::string::npos) << server.log();
    auto stub = server.Stub();
    EXPECT_TRUE(server.Extract(Request("torus", 0)).status.ok());
    EXPECT_EQ(server.Extract(Request("bad", 0)).status.error_code(), grpc::StatusCode::NOT_FOUND);
  }
  testing::WriteFile(dir + "/none.toml", "[[volume]]\nid = \"bad\"\npath = \"bad.nrrd\"\n");
  const auto none = testing::Run(std::string(ARISO_SERVER) + " --listen 127.0.0.1:0 --catalog " + dir + "/none.toml");
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("no volume loaded"), std::string::npos) << none.err;
  testing::WriteFile(dir + "/broken.toml", "[[volume]\n");
  const auto broken =
      testing::Run(std::string(ARISO_SERVER) + " --listen 127.0.0.1:0 --catalog " + dir + "/broken.toml");
  EXPECT_EQ(broken.exit_code, 2);
  EXPECT_NE(broken.err.find("broken.toml:1:"), std::string::npos) << broken.err;
}

// A volume whose reader process dies (here: killed with SIGSEGV while it
// waits to open a FIFO, as a reader library's crash would end it) fails to
// load, said in the log with the signal; the server serves the others.
TEST(ServiceStart, AVolumeWhoseReaderCrashesFailsAloneAndTheOthersAreServed) {
  const std::string dir = testing::TempDir();
  const std::string fifo = dir + "/stuck.raw";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  testing::WriteFile(dir + "/crash.toml",
                     "[[volume]]\nid = \"stuck\"\npath = \"stuck.raw\"\ndims = [4, 4, 4]\ntype = \"uint8\"\n"
                     "[[volume]]\nid = \"torus\"\npath = \"synth:torus:24\"\n");
  ServerProcess server("--catalog " + dir + "/crash.toml", "bound to 127.0.0.1:");
  ASSERT_TRUE(server.ok()) << server.log();
  // The reader: a child of the server, blocked opening the FIFO.
  pid_t reader = -1;
  for (int i = 0; i < 600 && reader < 0; ++i) {
    for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
      std::ifstream stat(entry.path() / "stat");
      std::string pid, name, state;
      pid_t parent = 0;
      if (stat >> pid >> name >> state >> parent && parent == server.pid()) reader = std::stoi(pid);
    }
    if (reader < 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GT(reader, 0) << "no reader process under the server: " << server.log();
  ASSERT_EQ(kill(reader, SIGSEGV), 0);
  for (int i = 0; i < 600 && server.log().find("listening on") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const std::string log = server.log();
  EXPECT_NE(log.find("volume 'stuck' failed to load: " + fifo + ": the reader process died of SIGSEGV"),
            std::string::npos)
      << log;
  EXPECT_TRUE(server.Extract(Request("torus", 0)).status.ok()) << log;
  EXPECT_EQ(server.Extract(Request("stuck", 0)).status.error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST(ServiceStart, TheExampleCatalogServes) {
  ServerProcess server(std::string("--catalog ") + ARISO_SOURCE_DIR + "/deploy/catalog.example.toml");
  ASSERT_TRUE(server.ok()) << server.log();
  const auto list = Client(server, "list");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("torus"), std::string::npos);
  EXPECT_NE(list.out.find("spheres4d"), std::string::npos);
  const auto r = Client(server, "extract torus --stats -");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string stats = testing::TempDir() + "/s.json";
  testing::WriteFile(stats, r.out);
  EXPECT_EQ(JsonQuery(stats, "d['topology']['euler_per_component'], d['cache']"),
            "[0] {'flags': 'miss', 'partition': 'miss', 'mesh': 'miss', 'tetrahedra': 'unused'}");
}

// grpc.health.v1.Health/Check by hand: a HealthCheckRequest naming
// `service` (field 1; empty: the whole server), and the reply's status is
// field 1: SERVING = 1 (bytes 08 01), NOT_SERVING = 2 (08 02).
grpc::Status HealthCheck(const std::shared_ptr<grpc::Channel>& channel, std::string* reply,
                         const std::string& service = "") {
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  std::string field;  // tag 0x0a, length, name
  if (!service.empty()) absl::StrAppend(&field, "\x0a", std::string(1, static_cast<char>(service.size())), service);
  grpc::Slice message(field);
  grpc::ByteBuffer request(&message, 1), response;
  std::promise<grpc::Status> status;
  stub.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request, &response,
                 [&](grpc::Status s) { status.set_value(s); });
  grpc::Status s = status.get_future().get();
  std::vector<grpc::Slice> slices;
  if (s.ok() && response.Dump(&slices).ok()) {
    for (const auto& slice : slices) reply->append(reinterpret_cast<const char*>(slice.begin()), slice.size());
  }
  return s;
}

// The server listens while it loads its volumes: health says NOT_SERVING
// (for the whole server and for the service, as Kubernetes' probes ask) and
// the methods UNAVAILABLE, which clients retry; then SERVING. The volume,
// 512 MiB of zeros gzip-compressed into 2 MB, takes ~1 s to load.
TEST(ServiceHealth, NotServingUntilTheVolumesAreLoaded) {
  const std::string dir = testing::TempDir();
  const std::string volume = dir + "/zeros.nrrd";
  testing::WriteFile(volume, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1024 1024 512\nencoding: gzip\n\n");
  const auto made = testing::Run("sh -c 'head -c 536870912 /dev/zero | gzip -1 >> " + volume + "'");
  ASSERT_EQ(made.exit_code, 0) << made.err;
  testing::WriteFile(dir + "/catalog.toml", "[[volume]]\nid = \"zeros\"\npath = \"zeros.nrrd\"\n");
  ServerProcess server("--catalog " + dir + "/catalog.toml", "bound to 127.0.0.1:");
  ASSERT_TRUE(server.ok()) << server.log();
  const auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
  const auto health = [&](const std::string& service) {
    std::string reply;
    const grpc::Status s = HealthCheck(channel, &reply, service);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return reply;
  };
  const std::string serving("\x08\x01", 2), not_serving("\x08\x02", 2);
  ASSERT_EQ(server.log().find("listening on"), std::string::npos) << "loaded too fast to test: " << server.log();
  EXPECT_EQ(health(""), not_serving);
  EXPECT_EQ(health("ariso.v1.IsosurfaceService"), not_serving);
  {
    grpc::ClientContext context;
    v1::ListVolumesResponse volumes;
    const grpc::Status s = server.Stub()->ListVolumes(&context, v1::ListVolumesRequest(), &volumes);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE);
    EXPECT_NE(s.error_message().find("loading its volumes"), std::string::npos) << s.error_message();
  }
  const bool loaded = [&] {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < until) {
      if (server.log().find("listening on") != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }();
  ASSERT_TRUE(loaded) << server.log();
  EXPECT_EQ(health(""), serving);
  EXPECT_EQ(health("ariso.v1.IsosurfaceService"), serving);
  grpc::ClientContext context;
  v1::ListVolumesResponse volumes;
  ASSERT_TRUE(server.Stub()->ListVolumes(&context, v1::ListVolumesRequest(), &volumes).ok());
  ASSERT_EQ(volumes.volumes_size(), 1);
  EXPECT_EQ(volumes.volumes(0).id(), "zeros");
}

// The token checks of a server with `--token-file DIR/token` reached with
// `client_args`: the right token passes; none, a wrong one, and every method
// without one end UNAUTHENTICATED before the handler runs (its request
// counters stay at zero); health stays open.
void ExpectTokenChecked(const ServerProcess& server, const std::string& dir, const std::string& client_args,
                        const std::shared_ptr<grpc::ChannelCredentials>& channel_credentials) {
  testing::WriteFile(dir + "/wrong", "guess\n");
  const std::string with_token = client_args + " --token-file " + dir + "/token";
  const auto good = Client(server, with_token + " list");
  EXPECT_EQ(good.exit_code, 0) << good.err;
  EXPECT_NE(good.out.find("genus2"), std::string::npos);
  for (const std::string& args :
       {client_args + " list", client_args + " --token-file " + dir + "/wrong list", client_args + " info genus2",
        client_args + " extract genus2", client_args + " prepare genus2 --band 0:0.1", client_args + " stats"}) {
    const auto r = Client(server, args);
    EXPECT_EQ(r.exit_code, 1) << args;
    EXPECT_EQ(r.err.rfind("ariso-client: UNAUTHENTICATED: ", 0), 0u) << r.err;
  }
  const auto stats = Client(server, with_token + " stats");
  ASSERT_EQ(stats.exit_code, 0) << stats.err;
  const std::string path = dir + "/stats.json";
  testing::WriteFile(path, stats.out);
  EXPECT_EQ(JsonQuery(path, "d['extract_requests'], d['prepare_requests']"), "0 0") << stats.out;
  const auto extract = Client(server, with_token + " extract moving-spheres --stats -");
  EXPECT_EQ(extract.exit_code, 0) << extract.err;
  std::string reply;
  const grpc::Status health = HealthCheck(grpc::CreateChannel(server.address(), channel_credentials), &reply);
  EXPECT_TRUE(health.ok()) << health.error_message();
  EXPECT_EQ(reply, std::string("\x08\x01", 2));
}

TEST(ServiceSecurity, TlsAndBearerToken) {
  const std::string dir = testing::TempDir();
  const auto gen =
      testing::Run(absl::StrCat("openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost -addext "
                                "subjectAltName=IP:127.0.0.1,DNS:localhost -keyout ",
                                dir, "/key.pem -out ", dir, "/cert.pem"));
  ASSERT_EQ(gen.exit_code, 0) << gen.err;
  testing::WriteFile(dir + "/token", "s3cret-token\n");
  ServerProcess server(
      absl::StrCat("--tls-cert ", dir, "/cert.pem --tls-key ", dir, "/key.pem --token-file ", dir, "/token"));
  ASSERT_TRUE(server.ok()) << server.log();
  grpc::SslCredentialsOptions ssl;
  ssl.pem_root_certs = testing::ReadFile(dir + "/cert.pem");
  ExpectTokenChecked(server, dir, absl::StrCat(" --tls-ca ", dir, "/cert.pem"), grpc::SslCredentials(ssl));
  // Plaintext to a TLS server fails.
  const auto plain = Client(server, "--token-file " + dir + "/token --timeout 2 list");
  EXPECT_EQ(plain.exit_code, 1);
  EXPECT_EQ(plain.err.rfind("ariso-client: UNAVAILABLE", 0), 0u) << plain.err;
}

TEST(ServiceSecurity, BearerTokenInPlaintextOnlyOnLoopback) {
  const std::string dir = testing::TempDir();
  testing::WriteFile(dir + "/token", "s3cret-token\n");
  ServerProcess server("--token-file " + dir + "/token");  // on 127.0.0.1
  ASSERT_TRUE(server.ok()) << server.log();
  ExpectTokenChecked(server, dir, "", grpc::InsecureChannelCredentials());
  const auto open = testing::Run(absl::StrCat(ARISO_SERVER, " --listen 0.0.0.0:0 --token-file ", dir, "/token"));
  EXPECT_EQ(open.exit_code, 2);
  EXPECT_NE(open.err.find("would travel in the clear"), std::string::npos) << open.err;
  EXPECT_EQ(open.err.find("loading"), std::string::npos) << "refused before loading volumes: " << open.err;
}

}  // namespace
}  // namespace ariso
