// Helpers shared by the test suites.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace ariso::testing {

// The shared folder (data/, cases/): $ARISO_SHARED_DIR, else the path CMake
// configured (../shared beside the checkout).
std::string SharedDir();
std::string SharedData(const std::string& name);  // SharedDir()/data/name

// A fresh empty folder under the build's temp area, removed at exit.
std::string TempDir();

// Writes `bytes` to `path` (binary).
void WriteFile(const std::string& path, const std::string& bytes);
std::string ReadFile(const std::string& path);

// Runs a shell command, capturing stdout and stderr; returns the exit code.
struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
CommandResult Run(const std::string& command);

// Evaluates a Python expression over the JSON object read from `json_path`
// (bound to `d`) with Debian's python3, an independent JSON parser; returns
// what it prints, without the final newline.
std::string JsonQuery(const std::string& json_path, const std::string& expr);

}  // namespace ariso::testing

#define ASSERT_OK(expr)                                                         \
  do {                                                                          \
    const ::absl::Status ariso_test_status_ = ::ariso::testing::AsStatus(expr); \
    ASSERT_TRUE(ariso_test_status_.ok()) << ariso_test_status_;                 \
  } while (false)

#define EXPECT_OK(expr)                                                         \
  do {                                                                          \
    const ::absl::Status ariso_test_status_ = ::ariso::testing::AsStatus(expr); \
    EXPECT_TRUE(ariso_test_status_.ok()) << ariso_test_status_;                 \
  } while (false)

namespace ariso::testing {
inline absl::Status AsStatus(const absl::Status& s) { return s; }
template <class T>
absl::Status AsStatus(const absl::StatusOr<T>& s) {
  return s.status();
}
}  // namespace ariso::testing
