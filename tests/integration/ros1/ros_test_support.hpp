// Process handling for the ROS 1 tests: a real rosmaster on a free loopback port, child
// processes in their own process group (so everything they start ends with them), bounded
// waits everywhere. The test process itself does not link ROS.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace cropnav::test {

/// A TCP port the kernel reports free on 127.0.0.1 (bind to port 0). Parallel tests each get
/// their own, so their masters never collide.
inline int free_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("no free loopback port");
  }
  const int port = ntohs(addr.sin_port);
  ::close(fd);
  return port;
}

inline bool port_accepts(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = fd >= 0 && ::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  if (fd >= 0) ::close(fd);
  return ok;
}

/// A child process with its own process group, stdout+stderr into `log_path`. The destructor
/// ends the whole group (SIGTERM, then SIGKILL after 2 s) and reaps it.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::vector<std::string>& env,
        const std::string& log_path)
      : log_path_(log_path) {
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      for (const std::string& kv : env) ::putenv(const_cast<char*>(kv.c_str()));
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
    ::setpgid(pid_, pid_);  // also from the parent: no race with an early signal
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() {
    if (running()) {
      ::kill(-pid_, SIGTERM);
      if (!wait(2.0)) {
        ::kill(-pid_, SIGKILL);
        wait(5.0);
      }
    }
  }

  bool running() {
    if (exited_) return false;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) record(status);
    return !exited_;
  }
  /// Waits up to timeout_s for the exit; true when it exited.
  bool wait(double timeout_s) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (running()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return true;
  }
  void signal(int signal_number) {
    if (running()) ::kill(pid_, signal_number);
  }
  /// Exit code, or 128 + signal; -1 while running.
  int exit_code() const { return exit_code_; }
  std::string output() const {
    std::ifstream in(log_path_);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  pid_t pid() const { return pid_; }

 private:
  void record(int status) {
    exited_ = true;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  std::string log_path_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
};

/// A scratch folder per test under the build tree.
inline std::string scratch_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(CROPNAV_BINARY_DIR) / "tests" /
                                    "ros1_tmp" / (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

/// `rosmaster --core` on a free loopback port, with ROS_HOME in `dir`.
class RosMaster {
 public:
  explicit RosMaster(const std::string& dir) : dir_(dir), port_(free_loopback_port()) {
    child_ = std::make_unique<Child>(
        std::vector<std::string>{"rosmaster", "--core", "-p", std::to_string(port_)}, env(),
        dir + "/rosmaster.log");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    while (!port_accepts(port_)) {
      if (!child_->running() || std::chrono::steady_clock::now() > deadline) {
        throw std::runtime_error("rosmaster did not start on port " + std::to_string(port_) + ": " +
                                 child_->output());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  std::string uri() const { return "http://127.0.0.1:" + std::to_string(port_); }
  int port() const { return port_; }
  /// Environment for every ROS process of the test.
  std::vector<std::string> env() const {
    return {"ROS_MASTER_URI=" + uri(),
            "ROS_IP=127.0.0.1",
            "ROS_HOME=" + dir_,
            "ROS_LOG_DIR=" + dir_ + "/log",
            "ROSCONSOLE_STDOUT_LINE_BUFFERED=1",
            "PYTHONUNBUFFERED=1"};
  }
  void kill() { child_.reset(); }

 private:
  std::string dir_;
  int port_;
  std::unique_ptr<Child> child_;
};

}  // namespace cropnav::test
