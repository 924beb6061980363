#include "test_util.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace ariso::testing {

std::string SharedDir() {
  if (const char* env = std::getenv("ARISO_SHARED_DIR"); env != nullptr && *env != '\0') return env;
  return ARISO_SHARED_DIR;
}

std::string SharedData(const std::string& name) { return SharedDir() + "/data/" + name; }

namespace {
struct TempRoot {
  std::filesystem::path path;
  TempRoot() {
    std::string templ = (std::filesystem::temp_directory_path() / "ariso-test-XXXXXX").string();
    path = mkdtemp(templ.data());
  }
  ~TempRoot() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};
}  // namespace

std::string TempDir() {
  static TempRoot root;
  static int counter = 0;
  const auto dir = root.path / std::to_string(counter++);
  std::filesystem::create_directories(dir);
  return dir.string();
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CommandResult Run(const std::string& command) {
  const std::string dir = TempDir();
  const std::string out = dir + "/stdout", err = dir + "/stderr";
  const int status = std::system((command + " >" + out + " 2>" + err).c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = ReadFile(out);
  r.err = ReadFile(err);
  return r;
}

std::string JsonQuery(const std::string& json_path, const std::string& expr) {
  const std::string script = TempDir() + "/query.py";
  WriteFile(script, "import json, math, sys\nd = json.load(open(sys.argv[1]))\nprint(" + expr + ")\n");
  const auto r = Run("/usr/bin/python3 " + script + " " + json_path);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::string out = r.out;
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

}  // namespace ariso::testing
