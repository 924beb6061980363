// deploy/cluster.sh and deploy/nginx/ariso.conf with real processes on
// loopback: 3 ariso-server replicas behind Debian's nginx. Queries for one
// volume always reach the same replica; volumes spread over replicas; a
// replica killed during an ariso-bench run costs latency, not queries; it
// serves again after `cluster.sh restart`.
#include <signal.h>

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <map>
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

Cluster Up(int n, const std::string& catalog) {
  Cluster c;
  c.dir = testing::TempDir() + "/cluster";
  const auto r = testing::Run(absl::StrCat("ARISO_SERVER=", ARISO_SERVER, " ", kScript, " up --replicas ", n,
                                           " --catalog ", catalog, " --dir ", c.dir, " -- --quiet"));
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

}  // namespace
}  // namespace ariso
