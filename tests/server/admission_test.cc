// Admission of work (server/admission.h): slots, the memory budget, the
// queue in arrival order, refusals, waiting cancelled; the estimate against
// measured peaks; and through a real server, identical cold requests all
// answered and distinct ones queued instead of refused.
#include "admission.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <future>
#include <optional>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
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
  // Cancelled while waiting: out of the queue, nothing held.
  waiting.cancelled = true;
  EXPECT_EQ(b.get().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(admission.counters().queued, 0);
  // At the head of the queue, larger than the whole budget: refused
  // without waiting for the running one.
  const auto huge = admission.Admit(101, nullptr);
  EXPECT_EQ(huge.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(huge.status().message().find("--work-mb"), std::string::npos) << huge.status();
  EXPECT_EQ(admission.counters().refused, 2u);
  EXPECT_EQ(admission.counters().running, 1);
}

// Estimates read the samples: they are made at the head of the queue, one
// at a time, and not at all for a call cancelled before its turn.
TEST(WorkAdmission, EstimatesAreMadeOneAtATimeAtTheHeadOfTheQueue) {
  WorkAdmission admission({.slots = 1, .budget_bytes = 100, .queue = 16});
  std::optional<WorkTicket> running(*admission.Admit(10, nullptr));
  std::atomic<int> estimating = 0, most = 0, made = 0;
  const auto estimate = [&]() -> absl::StatusOr<WorkNeed> {
    most = std::max(most.load(), ++estimating);
    std::this_thread::sleep_for(2ms);
    --estimating;
    ++made;
    return WorkNeed{.bytes = 10, .advice = {}};
  };
  FlagMonitor cancelled;
  std::vector<std::future<absl::Status>> calls;
  for (int i = 0; i < 8; ++i) {
    calls.push_back(std::async(std::launch::async,
                               [&, i] { return admission.Admit(estimate, i == 7 ? &cancelled : nullptr).status(); }));
    while (admission.counters().queued < i + 1) std::this_thread::sleep_for(1ms);
  }
  // While one runs only the head has been estimated: the others wait for
  // their turn.
  std::this_thread::sleep_for(20ms);
  EXPECT_EQ(made, 1);
  cancelled.cancelled = true;
  EXPECT_EQ(calls[7].get().code(), absl::StatusCode::kCancelled);
  running.reset();
  // Each runs (and frees its slot at once) in turn.
  for (int i = 0; i < 7; ++i) EXPECT_TRUE(calls[static_cast<size_t>(i)].get().ok());
  EXPECT_EQ(made, 7);
  EXPECT_EQ(most, 1);
  EXPECT_EQ(admission.counters().running, 0);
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
  testing::ServerProcess server("--catalog " + testing::HeadCatalog() + " --max-inflight 1 --quiet");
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

// A computation queued behind another tells its client so ("queued"
// progress messages) before its own stages start.
TEST(WorkAdmission, AQueuedComputationSaysSo) {
  testing::ServerProcess server("--catalog " + testing::HeadCatalog() + " --max-inflight 1 --quiet");
  ASSERT_TRUE(server.ok()) << server.log();
  client::Connection connection;
  connection.server = server.address();
  auto c = client::Client::Connect(connection);
  ASSERT_TRUE(c.ok());
  auto first = std::async(std::launch::async, [&] { return c->Extract(Cold("head", 1150, 1050, 1250)); });
  // The first is running once its own progress would show; wait for its slot to be taken.
  auto stub = server.Stub();
  for (int i = 0; i < 500; ++i) {
    v1::ServerStats stats;
    grpc::ClientContext context;
    ASSERT_TRUE(stub->GetStats(&context, {}, &stats).ok());
    if (stats.inflight() == 1) break;
    std::this_thread::sleep_for(10ms);
  }
  v1::ExtractRequest second = Cold("head", 1150, 1100, 1200);
  second.set_progress(true);
  std::vector<std::string> stages;
  const client::Received got = c->Extract(second, [&](const v1::Progress& p) {
    if (stages.empty() || stages.back() != p.stage()) stages.push_back(p.stage());
  });
  ASSERT_TRUE(got.status.ok()) << got.status.error_message();
  ASSERT_TRUE(first.get().status.ok());
  ASSERT_FALSE(stages.empty());
  EXPECT_EQ(stages.front(), "queued") << absl::StrJoin(stages, " ");
  EXPECT_NE(std::find(stages.begin(), stages.end(), "conform"), stages.end()) << absl::StrJoin(stages, " ");
}

// Work larger than the whole budget is refused at once, and the message
// says what would fit; the server serves on.
TEST(WorkAdmission, TooLargeIsRefusedAtOnceSayingWhatWouldFit) {
  testing::ServerProcess server("--catalog " + testing::HeadCatalog() + " --work-mb 25 --quiet");
  ASSERT_TRUE(server.ok()) << server.log();
  const auto start = std::chrono::steady_clock::now();
  const client::Received refused = server.Extract(Cold("head", 1150, 1000, 1300));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  const std::string& message = refused.status.error_message();
  EXPECT_NE(message.find("retrying will not help"), std::string::npos) << message;
  EXPECT_NE(message.find("--work-mb"), std::string::npos) << message;
  EXPECT_NE(message.find("full resolution"), std::string::npos) << message;
  EXPECT_NE(message.find("narrower band"), std::string::npos) << message;
  EXPECT_LT(seconds, 0.5) << "the survey only, no computation";  // a cold run of this band takes ~1.5 s
  // What it named fits: full resolution is served.
  ExtractQuery full;
  full.volume_id = "head";
  full.request.isovalue = 1150;
  full.request.full = true;
  EXPECT_TRUE(server.Extract(ToProto(full)).status.ok());
}

}  // namespace
}  // namespace ariso::server
