// Admission of work (server/admission.h): slots, the memory budget, the
// queue in arrival order, refusals, waiting cancelled; the estimate against
// measured peaks; and through a real server, identical cold requests all
// answered and distinct ones queued instead of refused.
#include "admission.h"

#include <gtest/gtest.h>

#include <atomic>
#include <future>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "request_proto.h"
#include "server_process.h"
#include "test_util.h"

namespace ariso::server {
namespace {

using namespace std::chrono_literals;

class FlagMonitor : public Monitor {
 public:
  bool Cancelled() const override { return cancelled; }
  std::atomic<bool> cancelled = false;
};

TEST(WorkAdmission, SlotsAndBudgetHoldComputationsBackInArrivalOrder) {
  WorkAdmission admission({.slots = 2, .budget_bytes = 100, .queue = 8});
  auto a = admission.Admit(60, nullptr);
  ASSERT_TRUE(a.ok());
  // 60 + 50 > 100: waits although a slot is free.
  auto b = std::async(std::launch::async, [&] { return admission.Admit(50, nullptr).ok(); });
  while (admission.counters().queued < 1) std::this_thread::sleep_for(1ms);
  // A small one behind it waits too, although 60 + 10 fits: first come,
  // first served. (Once 60 is freed both run; which thread returns first
  // is up to the scheduler.)
  auto c = std::async(std::launch::async, [&] { return admission.Admit(10, nullptr).ok(); });
  while (admission.counters().queued < 2) std::this_thread::sleep_for(1ms);
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(admission.counters().queued, 2);
  EXPECT_EQ(admission.counters().running, 1);
  { auto drop = std::move(*a); }  // frees 60
  EXPECT_TRUE(b.get());
  EXPECT_TRUE(c.get());
  const AdmissionCounters n = admission.counters();
  EXPECT_EQ(n.running, 0);
  EXPECT_EQ(n.admitted_bytes, 0u);
  EXPECT_EQ(n.admitted, 3u);
  EXPECT_EQ(n.waited, 2u);
}

TEST(WorkAdmission, RefusesAFullQueueAndWhatNeverFits) {
  WorkAdmission admission({.slots = 1, .budget_bytes = 100, .queue = 1});
  auto a = admission.Admit(10, nullptr);
  ASSERT_TRUE(a.ok());
  FlagMonitor waiting;
  auto b = std::async(std::launch::async, [&] { return admission.Admit(10, &waiting).status(); });
  while (admission.counters().queued < 1) std::this_thread::sleep_for(1ms);
  const auto full = admission.Admit(10, nullptr);
  EXPECT_EQ(full.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(full.status().message().find("retry"), std::string::npos) << full.status();
  const auto huge = admission.Admit(101, nullptr);
  EXPECT_EQ(huge.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(huge.status().message().find("--work-mb"), std::string::npos) << huge.status();
  // Cancelled while waiting: out of the queue, nothing held.
  waiting.cancelled = true;
  EXPECT_EQ(b.get().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(admission.counters().queued, 0);
  EXPECT_EQ(admission.counters().refused, 2u);
  EXPECT_EQ(admission.counters().running, 1);
}

// Peak RSS (KiB) of an `ariso extract` run, from /usr/bin/time.
int64_t PeakKiB(const std::string& args) {
  const std::string out = testing::TempDir();
  const auto r = testing::Run(absl::StrCat("/usr/bin/time -f 'peak %M' ", ARISO_CLI, " extract ", args, " --out ", out,
                                           "/m.ply 2>&1 >/dev/null | tail -n 1"));
  const size_t at = r.out.find("peak ");
  return at == std::string::npos ? -1 : std::stoll(r.out.substr(at + 5));
}

// The estimate bounds the measured working memory of the pipeline, and not
// by absurd margins where surfaces are busy.
TEST(WorkAdmission, TheEstimateBoundsMeasuredPeaks) {
  ASSERT_EQ(testing::Run("test -x /usr/bin/time").exit_code, 0) << "/usr/bin/time missing (Debian package time)";
  const int64_t baseline = PeakKiB(testing::SharedData("nucleon.nrrd") + " --iso 100");
  ASSERT_GT(baseline, 0);
  struct Case {
    std::string file, args;
    int64_t vertices, sample_bytes;
    WorkKind kind;
  };
  for (const Case& c :
       {Case{"ct_head_cranium0051.nrrd", "--iso 300 --band 200:400", 256 * 256 * 108, 2 * 256 * 256 * 108,
             WorkKind::kCold},
        Case{"walnut_ct.nrrd", "--iso 100", 128 * 96 * 114, 2 * 128 * 96 * 114, WorkKind::kCold},
        Case{"embryo.nrrd", "--iso 60", 256 * 256 * 256, 256 * 256 * 256, WorkKind::kCold},
        Case{"walnut_ct.nrrd", "--iso 100 --full", 128 * 96 * 114, 2 * 128 * 96 * 114, WorkKind::kExtraction}}) {
    const int64_t peak = PeakKiB(testing::SharedData(c.file) + " " + c.args);
    ASSERT_GT(peak, 0) << c.file;
    const double measured = static_cast<double>((peak - baseline) * 1024 - c.sample_bytes);
    const double estimate = static_cast<double>(WorkBytes(c.vertices, 3, c.kind));
    std::printf("%s %s: %.0f bytes per vertex measured, %.0f estimated\n", c.file.c_str(), c.args.c_str(),
                measured / static_cast<double>(c.vertices), estimate / static_cast<double>(c.vertices));
    EXPECT_LE(measured, estimate) << c.file << " " << c.args;
  }
}

v1::ExtractRequest Cold(const std::string& id, double iso, double lo, double hi) {
  ExtractQuery q;
  q.volume_id = id;
  q.request.isovalue = iso;
  q.request.band = Band{lo, hi};
  return ToProto(q);
}

// Eight identical cold requests are one computation: all answered, with
// one slot; eight different ones wait their turn instead of being refused.
TEST(WorkAdmission, CountsComputationsNotCalls) {
  const std::string dir = testing::TempDir();
  testing::WriteFile(dir + "/catalog.toml",
                     absl::StrCat("[[volume]]\nid = \"head\"\npath = \"", testing::SharedData("ct_head_headsq.nrrd"),
                                  "\"\nisovalue = 1000\n"));
  testing::ServerProcess server("--catalog " + dir + "/catalog.toml --max-inflight 1 --quiet");
  ASSERT_TRUE(server.ok()) << server.log();
  for (const bool identical : {true, false}) {
    std::vector<std::future<client::Received>> calls;
    for (int i = 0; i < 8; ++i) {
      const v1::ExtractRequest r = identical ? Cold("head", 1000, 900, 1100) : Cold("head", 1000, 800 - i, 1200 + i);
      calls.push_back(std::async(std::launch::async, [&server, r] { return server.Extract(r, 120); }));
    }
    for (auto& call : calls) {
      const client::Received got = call.get();
      EXPECT_TRUE(got.status.ok()) << (identical ? "identical: " : "distinct: ") << got.status.error_message();
    }
  }
  auto stub = server.Stub();
  v1::ServerStats stats;
  grpc::ClientContext context;
  ASSERT_TRUE(stub->GetStats(&context, {}, &stats).ok());
  EXPECT_EQ(stats.rejected_busy(), 0u);
  EXPECT_EQ(stats.inflight(), 0u);
  EXPECT_GE(stats.waited(), 1u);  // the distinct ones queued behind each other
  EXPECT_EQ(stats.work_used_bytes(), 0u);
}

}  // namespace
}  // namespace ariso::server
