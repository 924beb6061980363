// Reads in a child process (volumes/isolated_read.h): the volume comes back
// whole (samples, geometry, affine, 3D and 4D), the read's own errors as
// they were, and a child that aborts, crashes, throws, exits or hangs ends
// as an error naming what it was reading, never as the caller's death.
#include "ariso/volumes/isolated_read.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "absl/status/status.h"

namespace ariso {
namespace {

using namespace std::chrono_literals;

class Recorder : public Monitor {
 public:
  void Progress(std::string_view stage, double fraction) const override {
    if (stage == "read") last = fraction;
  }
  bool Cancelled() const override { return cancel; }
  mutable std::atomic<double> last = -1;
  std::atomic<bool> cancel = false;
};

TEST(IsolatedRead, TheVolumeComesBackWhole) {
  std::vector<int16_t> samples(3 * 4 * 5);
  for (size_t i = 0; i < samples.size(); ++i) samples[i] = static_cast<int16_t>(i * 37 % 101 - 50);
  Grid<3> grid = *MakeGrid<3>({3, 4, 5}, samples, {0.5, 0.75, 2.0}, {-1, 2, 3.5});
  grid.index_to_world = std::array<double, 12>{0, 0.5, 0, 1, -0.75, 0, 0, 2, 0, 0, 2, 3};
  Recorder monitor;
  const absl::StatusOr<Volume> got = ReadIsolated("three",
                                                  [&](const ReadOptions& o) -> absl::StatusOr<Volume> {
                                                    o.monitor->Progress("read", 0.5);
                                                    return grid;
                                                  },
                                                  {.monitor = &monitor});
  ASSERT_TRUE(got.ok()) << got.status();
  const Grid<3>& back = std::get<Grid<3>>(*got);
  EXPECT_EQ(back.dims, grid.dims);
  EXPECT_EQ(back.spacing, grid.spacing);
  EXPECT_EQ(back.origin, grid.origin);
  EXPECT_EQ(back.index_to_world, grid.index_to_world);
  EXPECT_EQ(std::get<std::vector<int16_t>>(back.samples), samples);
  EXPECT_EQ(back.range.min, -50);
  EXPECT_EQ(monitor.last, 0.5);

  std::vector<float> values(2 * 2 * 2 * 3);
  for (size_t i = 0; i < values.size(); ++i) values[i] = 0.25f * static_cast<float>(i);
  const Grid<4> four = *MakeGrid<4>({2, 2, 2, 3}, values);
  const auto got4 = ReadIsolated("four", [&](const ReadOptions&) -> absl::StatusOr<Volume> { return four; }, {});
  ASSERT_TRUE(got4.ok()) << got4.status();
  EXPECT_EQ(std::get<std::vector<float>>(std::get<Grid<4>>(*got4).samples), values);
  EXPECT_FALSE(std::get<Grid<4>>(*got4).index_to_world.has_value());
}

TEST(IsolatedRead, TheReadsOwnErrorsAndLimitsHold) {
  const auto missing = ReadIsolated(
      "x", [](const ReadOptions&) -> absl::StatusOr<Volume> { return absl::NotFoundError("x: no such file"); }, {});
  EXPECT_EQ(missing.status(), absl::NotFoundError("x: no such file"));
  // The caller's cap holds for what the child sends.
  const Grid<3> big = *MakeGrid<3>({64, 64, 64}, std::vector<uint8_t>(64 * 64 * 64));
  const auto capped =
      ReadIsolated("big", [&](const ReadOptions&) -> absl::StatusOr<Volume> { return big; }, {.max_bytes = 1000});
  EXPECT_EQ(capped.status().code(), absl::StatusCode::kInvalidArgument) << capped.status();
}

TEST(IsolatedRead, AChildThatDiesIsAnErrorNamingItsFile) {
  const auto aborted = ReadIsolated("series",
                                    [](const ReadOptions&) -> absl::StatusOr<Volume> {
                                      io_internal::NoteReading("slice-7.dcm");
                                      std::fprintf(stderr, "lib.cxx:386: Assertion `0' failed.\n");
                                      std::abort();
                                    },
                                    {});
  EXPECT_EQ(aborted.status().code(), absl::StatusCode::kInvalidArgument);
  for (const char* part : {"series: the reader process died of SIGABRT", "while reading slice-7.dcm",
                           "lib.cxx:386: Assertion `0' failed."}) {
    EXPECT_NE(aborted.status().message().find(part), std::string::npos) << part << " in " << aborted.status();
  }
  const auto crashed = ReadIsolated("v",
                                    [](const ReadOptions&) -> absl::StatusOr<Volume> {
                                      raise(SIGSEGV);
                                      return absl::UnknownError("not reached");
                                    },
                                    {});
  EXPECT_NE(crashed.status().message().find("SIGSEGV"), std::string::npos) << crashed.status();
  const auto threw = ReadIsolated(
      "v", [](const ReadOptions&) -> absl::StatusOr<Volume> { throw std::runtime_error("bad item length"); }, {});
  EXPECT_EQ(threw.status(), absl::InvalidArgumentError("the reader threw: bad item length"));
  const auto exited = ReadIsolated("v", [](const ReadOptions&) -> absl::StatusOr<Volume> { _exit(3); }, {});
  EXPECT_NE(exited.status().message().find("ended (exit code 3) without an answer"), std::string::npos)
      << exited.status();
}

TEST(IsolatedRead, CancellingKillsAHungChild) {
  Recorder monitor;
  std::thread cancel([&] {
    std::this_thread::sleep_for(200ms);
    monitor.cancel = true;
  });
  const auto start = std::chrono::steady_clock::now();
  const auto hung = ReadIsolated("v",
                                 [](const ReadOptions&) -> absl::StatusOr<Volume> {
                                   std::this_thread::sleep_for(600s);
                                   return absl::UnknownError("not reached");
                                 },
                                 {.monitor = &monitor});
  cancel.join();
  EXPECT_EQ(hung.status().code(), absl::StatusCode::kCancelled);
  EXPECT_LT(std::chrono::steady_clock::now() - start, 10s);
}

}  // namespace
}  // namespace ariso
