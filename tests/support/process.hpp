// Runs a shell command for tests and returns its exit code and combined output.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace cropnav::test {

struct ProcessResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

inline ProcessResult run_process(const std::string& command) {
  ProcessResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

/// `cropnav ARGS` with the test plugins first on the search path.
inline ProcessResult run_cropnav(const std::string& args, bool with_test_plugins = true) {
  std::string env = with_test_plugins
                        ? std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_TEST_PLUGIN_DIR + " "
                        : std::string("CROPNAV_PLUGIN_PATH= ");
  return run_process(env + CROPNAV_BIN + " " + args);
}

}  // namespace cropnav::test
