// deploy/cluster.sh and deploy/nginx/ariso.conf with real processes on
// loopback: 3 ariso-server replicas behind Debian's nginx. Queries for one
// volume always reach the same replica; volumes spread over replicas; a
// replica killed during an ariso-bench run costs latency, not queries; it
// serves again after `cluster.sh restart`; a replica killed at each point of
// a call (before the header, between chunks, after the last chunk, during a
// Prepare) costs no call, and the mesh is the one an undisturbed call gets.
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <future>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "connection.h"
#include "request_proto.h"
#include "test_util.h"

namespace ariso {
namespace {

namespace v1 = ariso::v1;

struct Cluster {
  std::string dir;
  std::vector<std::pair<std::string, int>> replicas;  // address, pid
  std::string balancer;
  std::string up_output;
};

const std::string kScript = std::string(ARISO_SOURCE_DIR) + "/deploy/cluster.sh";

// `ids` each name neghip (66^3): small, so cold queries take milliseconds.
std::string WriteCatalog(const std::string& dir, const std::vector<std::string>& ids) {
  std::string toml;
  for (const std::string& id : ids) {
    absl::StrAppend(&toml, "[[volume]]\nid = \"", id, "\"\npath = \"", testing::SharedData("neghip.nrrd"),
                    "\"\nisovalue = 60\n\n");
  }
  testing::WriteFile(dir + "/catalog.toml", toml);
  return dir + "/catalog.toml";
}

Cluster Up(int n, const std::string& catalog, const std::string& up_args = "", const std::string& server_args = "") {
  Cluster c;
  c.dir = testing::TempDir() + "/cluster";
  const auto r =
      testing::Run(absl::StrCat("ARISO_SERVER=", ARISO_SERVER, " ", kScript, " up --replicas ", n, " --catalog ",
                                catalog, " --dir ", c.dir, " ", up_args, " -- --quiet ", server_args));
  c.up_output = r.out + r.err;
  std::istringstream lines(r.out);
  std::string kind, address;
  while (lines >> kind >> address) {
    if (kind == "replica") {
      int pid = 0;
      lines >> pid;
      c.replicas.emplace_back(address, pid);
    } else if (kind == "balancer") {
      c.balancer = address;
    }
  }
  return c;
}

void Down(const Cluster& c) { testing::Run(absl::StrCat(kScript, " down --dir ", c.dir)); }

client::Client Connect(const std::string& address) {
  client::Connection connection;
  connection.server = address;
  connection.timeout = 60;
  return *client::Client::Connect(connection);
}

uint64_t Extracts(const std::string& replica) {
  const client::Client c = Connect(replica);
  v1::ServerStats stats;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  return c.stub().GetStats(&context, {}, &stats).ok() ? stats.extract_requests() : 0;
}

v1::ExtractRequest Query(const std::string& id, double iso) {
  ExtractQuery q;
  q.volume_id = id;
  q.request.isovalue = iso;
  return ToProto(q);
}

TEST(Cluster, EachVolumeStaysOnOneReplicaAndVolumesSpread) {
  const std::vector<std::string> ids = {"v0", "v1", "v2", "v3", "v4", "v5", "v6", "v7"};
  const Cluster c = Up(3, WriteCatalog(testing::TempDir(), ids));
  ASSERT_EQ(c.replicas.size(), 3u) << c.up_output;
  ASSERT_FALSE(c.balancer.empty()) << c.up_output;
  const client::Client through = Connect(c.balancer);
  std::set<std::string> owners;
  for (const std::string& id : ids) {
    std::vector<uint64_t> before;
    for (const auto& [address, pid] : c.replicas) before.push_back(Extracts(address));
    for (int k = 0; k < 4; ++k) {
      const client::Received r = through.Extract(Query(id, 50 + 5 * k));
      ASSERT_TRUE(r.status.ok()) << id << ": " << client::StatusText(r.status);
    }
    std::vector<uint64_t> grew;
    for (size_t i = 0; i < c.replicas.size(); ++i) grew.push_back(Extracts(c.replicas[i].first) - before[i]);
    // All four on one replica, none on the others.
    const auto owner = std::max_element(grew.begin(), grew.end()) - grew.begin();
    EXPECT_EQ(grew[static_cast<size_t>(owner)], 4u) << id;
    for (size_t i = 0; i < grew.size(); ++i) {
      if (static_cast<ptrdiff_t>(i) != owner) {
        EXPECT_EQ(grew[i], 0u) << id << " reached replica " << i;
      }
    }
    owners.insert(c.replicas[static_cast<size_t>(owner)].first);
  }
  EXPECT_GE(owners.size(), 2u) << "8 volumes all hashed to one of 3 replicas";
  Down(c);
  for (const auto& [address, pid] : c.replicas) EXPECT_NE(kill(pid, 0), 0) << "replica " << pid << " still runs";
}

TEST(Cluster, AReplicaKilledDuringALoadRunCostsNoQuery) {
  const Cluster c = Up(3, WriteCatalog(testing::TempDir(), {"head"}));
  ASSERT_EQ(c.replicas.size(), 3u) << c.up_output;
  // Which replica holds "head".
  const client::Client through = Connect(c.balancer);
  std::vector<uint64_t> before;
  for (const auto& [address, pid] : c.replicas) before.push_back(Extracts(address));
  ASSERT_TRUE(through.Extract(Query("head", 60)).status.ok());
  size_t owner = 0;
  for (size_t i = 0; i < c.replicas.size(); ++i) {
    if (Extracts(c.replicas[i].first) > before[i]) owner = i;
  }
  const std::string json = testing::TempDir() + "/load.json";
  auto bench = std::async(std::launch::async, [&] {
    return testing::Run(absl::StrCat(ARISO_BENCH, " --server ", c.balancer,
                                     " load head --band 40:80 --mix mixed --concurrency 4 --duration 6 --json ", json));
  });
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ASSERT_EQ(kill(c.replicas[owner].second, SIGKILL), 0);
  const auto run = bench.get();
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_EQ(testing::JsonQuery(json, "d['errors']"), "{}") << run.out;
  EXPECT_GT(std::stoi(testing::JsonQuery(json, "d['completed']")), 10) << run.out;
  std::printf("%s\n", run.out.c_str());
  // Restarted, it serves again on its port.
  const auto restarted = testing::Run(
      absl::StrCat("ARISO_SERVER=", ARISO_SERVER, " ", kScript, " restart --dir ", c.dir, " --replica ", owner + 1));
  ASSERT_EQ(restarted.exit_code, 0) << restarted.out << restarted.err;
  EXPECT_NE(restarted.out.find("replica " + c.replicas[owner].first), std::string::npos) << restarted.out;
  EXPECT_TRUE(Connect(c.replicas[owner].first).Extract(Query("head", 61)).status.ok());
  Down(c);
}

// How many times replica k's log says it paused at `point`.
int Pauses(const Cluster& c, size_t k, const std::string& point) {
  std::ifstream log(absl::StrCat(c.dir, "/replica-", k + 1, ".log"));
  const std::string marker = "ariso-server: test pause at " + point;
  int n = 0;
  for (std::string line; std::getline(log, line);) n += line == marker;
  return n;
}

// A call made through the balancer: its status, mesh bytes, and the statuses
// of the attempts that broke and were retried.
struct CallResult {
  grpc::Status status;
  std::string bytes;
  std::vector<grpc::Status> broken;
};

// Starts replica k again once its killed process `pid` is gone; its new pid
// (0 when it did not start).
int Restart(const Cluster& c, size_t k, int pid) {
  for (int wait = 0; kill(pid, 0) == 0 && wait < 1000; ++wait) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // until it is reaped
  }
  const auto restarted = testing::Run(
      absl::StrCat("ARISO_SERVER=", ARISO_SERVER, " ", kScript, " restart --dir ", c.dir, " --replica ", k + 1));
  std::istringstream line(restarted.out);
  std::string kind, address;
  int new_pid = 0;
  line >> kind >> address >> new_pid;
  return restarted.exit_code == 0 && kind == "replica" ? new_pid : 0;
}

int KillTrials() {
  const char* env = std::getenv("ARISO_KILL_TRIALS");
  return env != nullptr ? std::max(1, std::atoi(env)) : 50;
}

// A replica killed at one point of a call (ariso-server --test-pause; the
// parameter), ARISO_KILL_TRIALS times (50): no call lost, every mesh the one
// an undisturbed call gets. Prints what the broken attempts got, for
// docs/reliability.md.
class AReplicaKilledAt : public ::testing::TestWithParam<std::string> {};

TEST_P(AReplicaKilledAt, CostsNoCall) {
  const std::string point = GetParam();
  const std::string catalog = testing::TempDir() + "/kill-catalog.toml";
  testing::WriteFile(
      catalog, absl::StrCat("[[volume]]\nid = \"head\"\npath = \"", testing::SharedData("ct_head_cranium0051.nrrd"),
                            "\"\nisovalue = 300.5\n\n[[volume]]\nid = \"neghip\"\npath = \"",
                            testing::SharedData("neghip.nrrd"), "\"\nisovalue = 60\n"));
  // Full resolution (662,434 triangles) in four Draco parts: four chunks, so
  // that a kill can land between two.
  ExtractQuery q;
  q.volume_id = "head";
  q.request.isovalue = 300.5;
  q.request.full = true;
  q.draco.parts = 4;
  v1::ExtractRequest extract = ToProto(q);
  extract.set_progress(true);  // before the header, the client may have had progress messages
  v1::PrepareRequest prepare;  // of a small volume: its partition takes milliseconds
  prepare.set_volume_id("neghip");
  prepare.set_isovalue(60);
  std::map<std::string, int> seen;  // what the broken attempts got
  // nginx holds a failed replica down for 1 s, not 5: the trials kill one
  // every second or so, and would otherwise find every replica held down.
  Cluster c = Up(3, catalog, "--fail-timeout 1", absl::StrCat("--test-pause ", point, ":100"));
  ASSERT_EQ(c.replicas.size(), 3u) << c.up_output;
  const client::Client through = Connect(c.balancer);
  std::vector<std::future<int>> restarting(c.replicas.size());  // the new pids
  const client::Received undisturbed = through.Extract(extract);
  ASSERT_TRUE(undisturbed.status.ok()) << client::StatusText(undisturbed.status);
  ASSERT_GE(undisturbed.chunks, 4) << undisturbed.header.DebugString();
  for (int trial = 0; trial < KillTrials(); ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    std::vector<int> before;
    for (size_t k = 0; k < c.replicas.size(); ++k) before.push_back(Pauses(c, k, point));
    auto call = std::async(std::launch::async, [&] {
      CallResult r;
      if (point == "prepare") {
        v1::PrepareResponse response;
        r.status = through.Call(
            "neghip",
            [&](grpc::ClientContext& context) { return through.stub().Prepare(&context, prepare, &response); },
            &r.broken);
      } else {
        client::Received got = through.Extract(extract);
        r.status = got.status;
        r.bytes = std::move(got.bytes);
        r.broken = std::move(got.broken);
      }
      return r;
    });
    // The replica that paused there is killed while it waits.
    std::optional<size_t> paused;
    for (int wait = 0; !paused && wait < 6000; ++wait) {
      for (size_t k = 0; k < c.replicas.size() && !paused; ++k) {
        if (Pauses(c, k, point) > before[k]) paused = k;
      }
      if (!paused) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_TRUE(paused.has_value()) << "no replica paused at " << point << " in 30 s";
    const size_t k = *paused;
    if (restarting[k].valid()) c.replicas[k].second = restarting[k].get();
    ASSERT_GT(c.replicas[k].second, 0) << "replica " << k + 1 << " did not restart";
    ASSERT_EQ(kill(c.replicas[k].second, SIGKILL), 0);
    const CallResult r = call.get();
    ASSERT_TRUE(r.status.ok()) << client::StatusText(r.status) << " after " << r.broken.size()
                               << " broken attempts; nginx:\n"
                               << testing::Run("tail -n 30 " + c.dir + "/error.log " + c.dir + "/access.log").out;
    if (point != "prepare") {
      ASSERT_TRUE(r.bytes == undisturbed.bytes) << "another mesh";
    }
    // Once a chunk went out, nginx cannot ask another replica: the client
    // saw the broken stream (so the kill landed mid-call).
    if (point == "chunk" || point == "end") {
      EXPECT_FALSE(r.broken.empty());
    }
    for (const grpc::Status& b : r.broken) ++seen[client::StatusText(b)];
    if (r.broken.empty()) ++seen["nothing (nginx or gRPC asked another replica)"];
    // Up again on its port while the next trials run (a call that reaches
    // it before it serves is moved on, as in a real restart).
    restarting[k] = std::async(std::launch::async, [&c, k, pid = c.replicas[k].second] { return Restart(c, k, pid); });
  }
  for (auto& r : restarting) {
    if (r.valid()) r.get();
  }
  Down(c);
  for (const auto& [status, n] : seen) std::printf("killed at %s: %d x %s\n", point.c_str(), n, status.c_str());
}

INSTANTIATE_TEST_SUITE_P(Cluster, AReplicaKilledAt, ::testing::Values("header", "chunk", "end", "prepare"),
                         [](const ::testing::TestParamInfo<std::string>& param) { return param.param; });

}  // namespace
}  // namespace ariso
