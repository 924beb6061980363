// A server under hostile input and load (docs/reliability.md): malformed,
// truncated and oversized messages; a thousand streams cancelled at once;
// 32 clients of mixed queries. Right status codes, no crash, memory back to
// its baseline and within volumes + cache + work budgets + 10 %, and the
// server still answers.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

#include <grpcpp/generic/generic_stub.h>

#include "absl/strings/str_cat.h"
#include "request_proto.h"
#include "server_process.h"
#include "test_util.h"

namespace ariso {
namespace {

namespace v1 = ariso::v1;
using testing::ServerProcess;

using testing::HeadCatalog;

v1::ServerStats Stats(const ServerProcess& server) {
  v1::ServerStats stats;
  grpc::ClientContext context;
  // 30 s: under ThreadSanitizer a server busy with 1,000 cancellations
  // took more than 10.
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  EXPECT_TRUE(server.Stub()->GetStats(&context, {}, &stats).ok());
  return stats;
}

// One unary call of raw bytes to `method`.
grpc::Status RawCall(const ServerProcess& server, const std::string& method, const std::string& bytes) {
  grpc::GenericStub stub(grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::Slice slice(bytes);
  grpc::ByteBuffer request(&slice, 1), response;
  std::promise<grpc::Status> status;
  stub.UnaryCall(&context, method, grpc::StubOptions(), &request, &response,
                 [&](grpc::Status s) { status.set_value(s); });
  return status.get_future().get();
}

void ExpectStillServing(const ServerProcess& server) {
  ExtractQuery q;
  q.volume_id = "head";
  q.request.isovalue = 1000;
  const client::Received r = server.Extract(ToProto(q), 60);
  EXPECT_TRUE(r.status.ok()) << r.status.error_message();
  EXPECT_GT(r.header.triangles(), 0);
}

TEST(Hostile, MalformedTruncatedAndOversizedMessagesAreRefused) {
  ServerProcess server("--catalog " + HeadCatalog() + " --quiet");
  ASSERT_TRUE(server.ok()) << server.log();
  v1::PrepareRequest prepare;
  prepare.set_volume_id("head");
  prepare.mutable_band()->set_lo(900);
  prepare.mutable_band()->set_hi(1100);
  const std::string whole = prepare.SerializeAsString();
  struct Case {
    std::string what, method, bytes;
    grpc::StatusCode code;
  };
  for (const Case& c : {
           Case{"garbage", "/ariso.v1.IsosurfaceService/GetVolume", "\xff\xff\xff\xff", grpc::StatusCode::INTERNAL},
           Case{"truncated", "/ariso.v1.IsosurfaceService/Prepare", whole.substr(0, whole.size() / 2),
                grpc::StatusCode::INTERNAL},
           Case{"a string field claiming 1 GB", "/ariso.v1.IsosurfaceService/GetVolume",
                std::string("\x0a\x80\x80\x80\x80\x04", 6) + "x", grpc::StatusCode::INTERNAL},
           Case{"2 MiB (the limit is 1 MiB)", "/ariso.v1.IsosurfaceService/GetVolume",
                "\x0a\x80\x80\x80\x01" + std::string(2 << 20, 'x'), grpc::StatusCode::RESOURCE_EXHAUSTED},
           Case{"an unknown method", "/ariso.v1.IsosurfaceService/Nope", "", grpc::StatusCode::UNIMPLEMENTED},
       }) {
    const grpc::Status s = RawCall(server, c.method, c.bytes);
    EXPECT_EQ(s.error_code(), c.code) << c.what << ": " << s.error_message();
  }
  ExpectStillServing(server);
}

// A thousand cold Extract streams, most waiting for room (--max-inflight 2),
// all cancelled by their clients at once: each ends CANCELLED, the queue
// and the work drain, memory comes back, and the server answers.
TEST(Hostile, AThousandStreamsCancelledAtOnce) {
  ServerProcess server("--catalog " + HeadCatalog() + " --max-inflight 2 --queue 2000 --quiet");
  ASSERT_TRUE(server.ok()) << server.log();
  ExpectStillServing(server);
  const uint64_t baseline = Stats(server).rss_bytes();
  auto stub = server.Stub();
  constexpr int kStreams = 1000;
  grpc::CompletionQueue queue;
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<std::unique_ptr<grpc::ClientAsyncReader<v1::ExtractResponse>>> readers;
  std::vector<grpc::Status> statuses(kStreams);
  for (int i = 0; i < kStreams; ++i) {
    ExtractQuery q;
    q.volume_id = "head";
    q.request.isovalue = 1000;
    q.request.band = Band{900.0 - i, 1100};  // each a new partition
    contexts.push_back(std::make_unique<grpc::ClientContext>());
    contexts.back()->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    readers.push_back(stub->AsyncExtract(contexts.back().get(), ToProto(q), &queue, reinterpret_cast<void*>(2 * i)));
  }
  int started = 0;
  void* tag = nullptr;
  bool ok = false;
  while (started < kStreams && queue.Next(&tag, &ok)) {
    const auto i = reinterpret_cast<intptr_t>(tag) / 2;
    readers[static_cast<size_t>(i)]->Finish(&statuses[static_cast<size_t>(i)], reinterpret_cast<void*>(2 * i + 1));
    ++started;
  }
  // Let them reach the server and queue up.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (Stats(server).queued() < 100 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_GE(Stats(server).queued(), 100u);
  for (auto& c : contexts) c->TryCancel();
  int finished = 0, cancelled = 0;
  while (finished < kStreams && queue.Next(&tag, &ok)) {
    const auto i = static_cast<size_t>(reinterpret_cast<intptr_t>(tag) / 2);
    ++finished;
    cancelled += statuses[i].error_code() == grpc::StatusCode::CANCELLED;
  }
  // A few may have finished before the cancellation.
  EXPECT_GE(cancelled, kStreams - 20);
  // The server lets go of them: nothing queued or running, memory back.
  v1::ServerStats after;
  const auto drain = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    after = Stats(server);
  } while ((after.queued() > 0 || after.inflight() > 0) && std::chrono::steady_clock::now() < drain);
  EXPECT_EQ(after.queued(), 0u);
  EXPECT_EQ(after.inflight(), 0u);
  EXPECT_EQ(after.work_used_bytes(), 0u);
  std::printf("RSS %.1f MiB before, %.1f MiB after the cancelled streams\n", static_cast<double>(baseline) / 1048576,
              static_cast<double>(after.rss_bytes()) / 1048576);
// ASan's quarantine and TSan's shadow and history keep memory resident.
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
  EXPECT_LT(after.rss_bytes(), baseline + (96u << 20));
#endif
  ExpectStillServing(server);
  queue.Shutdown();
  while (queue.Next(&tag, &ok)) {
  }
}

// 32 clients, 2,000 mixed queries (repeat, sweep, explore): none fails, and
// the resident memory, sampled throughout, stays within what the server
// held once its volumes were loaded (volumes, code, gRPC, thread pools)
// plus the cache and work budgets plus 10 % of them.
TEST(Hostile, ThirtyTwoClientsOfMixedQueriesWithinTheMemoryBound) {
  ServerProcess server("--catalog " + HeadCatalog() + " --cache-mb 256 --work-mb 256 --max-inflight 4 --quiet");
  ASSERT_TRUE(server.ok()) << server.log();
  const uint64_t start = Stats(server).rss_bytes();
  std::atomic<bool> running = true;
  std::atomic<uint64_t> peak = 0;
  std::thread sampler([&] {
    while (running) {
      peak = std::max<uint64_t>(peak, Stats(server).rss_bytes());
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  const std::string json = testing::TempDir() + "/load.json";
  const auto run = testing::Run(absl::StrCat(ARISO_BENCH, " --server ", server.address(),
                                             " load head --band 600:1400 --mix mixed --concurrency 32 --requests 2000 "
                                             "--json ",
                                             json));
  running = false;
  sampler.join();
  std::printf("%s", run.out.c_str());
  EXPECT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_EQ(testing::JsonQuery(json, "d['errors'], d['completed']"), "{} 2000");
  const v1::ServerStats stats = Stats(server);
  const uint64_t bound = start + (stats.cache_budget_bytes() + stats.work_budget_bytes()) * 11 / 10;
  std::printf("peak RSS %.1f MiB; at start %.1f MiB (volumes %.1f MiB), bound %.1f MiB\n",
              static_cast<double>(peak) / 1048576, static_cast<double>(start) / 1048576,
              static_cast<double>(stats.volume_bytes()) / 1048576, static_cast<double>(bound) / 1048576);
  EXPECT_LE(peak, bound);
}

}  // namespace
}  // namespace ariso
