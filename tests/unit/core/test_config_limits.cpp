// Inputs too big, too many or not files at all: `cropnav check` must refuse each with exit 2, a
// message naming the file, without a blow-up in time and without growing large. The inputs are
// generated here (they are big, or are FIFOs) rather than kept in scenarios/bad/.
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <boost/filesystem.hpp>
#include <catch2/catch.hpp>
#include <chrono>
#include <fstream>

#include "process.hpp"

namespace fs = boost::filesystem;

namespace {

const char* kSections =
    "backend: {plugin: fixture}\nrobot: {plugin: fixture}\ndetector: {plugin: fixture}\n"
    "controller: {plugin: fixture}\n";

struct TempDir {
  fs::path path = fs::temp_directory_path() / fs::unique_path("cropnav-limits-%%%%%%%%");
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

void write(const fs::path& file, const std::string& text) {
  std::ofstream out(file.string(), std::ios::binary);
  out << text;
}

struct Checked {
  cropnav::test::ProcessResult result;
  double seconds = 0.0;      // wall clock: a guard against hangs
  double cpu_seconds = 0.0;  // user + system: what the loader costs, whatever else runs
  double max_rss_mb = 0.0;   // of the command and what it ran
};

// `cropnav check SCENARIO` through /bin/sh, reaped with wait4() for its own peak memory.
Checked check(const fs::path& scenario) {
  const std::string command = std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_TEST_PLUGIN_DIR +
                              " timeout 20 " + CROPNAV_BIN + " check " + scenario.string() +
                              " 2>&1";
  Checked checked;
  int pipe_fds[2];
  REQUIRE(::pipe(pipe_fds) == 0);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::dup2(pipe_fds[1], STDOUT_FILENO);
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    ::execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  char buffer[4096];
  ssize_t n = 0;
  while ((n = ::read(pipe_fds[0], buffer, sizeof(buffer))) > 0) {
    checked.result.output.append(buffer, static_cast<size_t>(n));
  }
  ::close(pipe_fds[0]);
  int status = 0;
  rusage usage{};
  REQUIRE(::wait4(pid, &status, 0, &usage) == pid);
  checked.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  checked.result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  checked.max_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  auto to_s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + t.tv_usec * 1e-6; };
  checked.cpu_seconds = to_s(usage.ru_utime) + to_s(usage.ru_stime);
  return checked;
}

// Best-of-three CPU time of `cropnav check FILE`: one run on a loaded machine is noisy.
double best_cpu_seconds(const fs::path& file) {
  double best = 1e9;
  for (int i = 0; i < 3; ++i) best = std::min(best, check(file).cpu_seconds);
  return best;
}

// The CPU time of `cropnav check` on a small file refused at its first world key: the process
// start (the dynamic loader) and the plugin scan. Costs are compared with it or with another
// input in the same test, never with a number of seconds, since CI machines differ in speed
// (speed goals live in tests/bench/).
double baseline_cpu_seconds() {
  static const double baseline = [] {
    TempDir dir;
    const fs::path file = dir.path / "small.yaml";
    write(file, std::string(kSections) + "world: {rows: 0}\n");
    return best_cpu_seconds(file);
  }();
  return baseline;
}

void require_refused(const Checked& checked, const std::string& located, const std::string& text) {
  INFO("output: " << checked.result.output.substr(0, 2000));
  CHECK(checked.result.exit_code == 2);
  CHECK_THAT(checked.result.output, Catch::Contains(located));
  CHECK_THAT(checked.result.output, Catch::Contains(text));
  CHECK(std::count(checked.result.output.begin(), checked.result.output.end(), '\n') == 1);
  CHECK(checked.result.output.size() < 2000);
  // Hang guards only (the unbounded loader took 16 s to forever on these inputs; bounded, each
  // takes about a second at most): CPU time, not wall time, since CTest runs tests in parallel.
  INFO("cpu " << checked.cpu_seconds << " s, wall " << checked.seconds << " s");
  CHECK(checked.cpu_seconds < 10.0);
  CHECK(checked.seconds < 15.0);
  CHECK(checked.max_rss_mb < 200.0);
}

std::string many_keys(int count) {
  std::string text = kSections;
  for (int i = 0; i < count; ++i) text += "key_" + std::to_string(i) + ": 1\n";
  return text + "key_17: 2\n";
}

}  // namespace

TEST_CASE("many top-level keys are checked in near-linear time", "[config][cli][limits]") {
  TempDir dir;
  const fs::path small = dir.path / "keys_10k.yaml";
  const fs::path large = dir.path / "many_keys.yaml";
  write(small, many_keys(10000));
  write(large, many_keys(80000));
  require_refused(check(large), large.string() + ":80005:1:", "key_17: duplicate key");
  // Eight times the keys: near-linear costs about eight times the extra CPU over the small
  // file, quadratic 64 times; the bound is their geometric middle (~22). Best of three, since
  // a single run on a loaded machine is noisy. A size ratio of 4 (10k/40k, then 20k/80k) left
  // too little room: under -j2 load the CPU times read up to 1.5x high or low (two vCPUs that
  // share a core), and the ratio crossed the bound of 8 (0.886 / 0.075 s, 2026-12-25).
  const double small_cpu = best_cpu_seconds(small);
  const double large_cpu = best_cpu_seconds(large);
  const double baseline = baseline_cpu_seconds();
  // The floor: the small file's extra is ~0.06 s idle; under load a high baseline reading left
  // it near 0 (failed once in a -j2 suite run beside other work). A quadratic loader costs
  // seconds on the large file, still far over 22 x 0.05 s.
  const double small_extra = std::max(small_cpu - baseline, 0.05);
  const double large_extra = large_cpu - baseline;
  INFO("extra cpu: 10k keys " << small_extra << " s, 80k keys " << large_extra << " s");
  CHECK(large_extra < 22.0 * small_extra);
}

TEST_CASE("an include diamond is parsed once per file", "[config][cli][limits]") {
  TempDir dir;
  const int depth = 15;
  for (int i = 0; i < depth; ++i) {
    const std::string next = "level_" + std::to_string(i + 1) + ".yaml";
    write(dir.path / ("level_" + std::to_string(i) + ".yaml"),
          "include: [" + next + ", " + next + "]\n");
  }
  write(dir.path / ("level_" + std::to_string(depth) + ".yaml"),
        std::string(kSections) + "world: {rows: 0}\n");
  // 2^15 loads without a cache; with it, each file once, and the error still points into the
  // deepest file.
  const fs::path last = dir.path / ("level_" + std::to_string(depth) + ".yaml");
  require_refused(check(dir.path / "level_0.yaml"), last.string() + ":5:", "world.rows");
  // The same files as a chain (each included once) cost the same as the diamond with the
  // cache; without it the diamond's 2^15 loads cost seconds.
  for (int i = 0; i < depth; ++i) {
    write(dir.path / ("chain_" + std::to_string(i) + ".yaml"),
          "include: [chain_" + std::to_string(i + 1) + ".yaml]\n");
  }
  write(dir.path / ("chain_" + std::to_string(depth) + ".yaml"),
        std::string(kSections) + "world: {rows: 0}\n");
  const double diamond_cpu = best_cpu_seconds(dir.path / "level_0.yaml");
  const double chain_cpu = best_cpu_seconds(dir.path / "chain_0.yaml");
  INFO("cpu: diamond " << diamond_cpu << " s, chain " << chain_cpu << " s");
  CHECK(diamond_cpu < 1.5 * chain_cpu + 0.05);
}

TEST_CASE("includes nested too deeply are refused", "[config][cli][limits]") {
  TempDir dir;
  const int depth = 40;
  for (int i = 0; i < depth; ++i) {
    write(dir.path / ("chain_" + std::to_string(i) + ".yaml"),
          "include: chain_" + std::to_string(i + 1) + ".yaml\n");
  }
  write(dir.path / ("chain_" + std::to_string(depth) + ".yaml"), kSections);
  require_refused(check(dir.path / "chain_0.yaml"), ":1:", "includes nested deeper than 16");
}

TEST_CASE("FIFOs and special files are refused by name, never read", "[config][cli][limits]") {
  TempDir dir;
  const fs::path fifo = dir.path / "scenario.fifo";
  REQUIRE(::mkfifo(fifo.string().c_str(), 0600) == 0);
  require_refused(check(fifo), fifo.string() + ": not a regular file", "FIFO");

  const fs::path includer = dir.path / "includes_fifo.yaml";
  write(includer, "include: [scenario.fifo]\n");
  require_refused(check(includer), fifo.string() + ": not a regular file", "FIFO");

  const fs::path proc = dir.path / "includes_proc.yaml";
  write(proc, "include: [/proc/self/mem]\n");
  require_refused(check(proc), "/proc/self/mem: can not be read", "I/O error");
}

TEST_CASE("a file over the size limit is refused before parsing", "[config][cli][limits]") {
  TempDir dir;
  const fs::path big = dir.path / "big.yaml";
  write(big, std::string(kSections) + "# " + std::string(5 << 20, 'x') + "\n");
  require_refused(check(big), big.string() + ":", "larger than 4194304 bytes");
  // Before parsing: about what a small file costs (parsing 5 MB would cost seconds).
  const double big_cpu = best_cpu_seconds(big);
  INFO("cpu: 5 MB file " << big_cpu << " s, small file " << baseline_cpu_seconds() << " s");
  CHECK(big_cpu < 1.5 * baseline_cpu_seconds() + 0.05);
}

TEST_CASE("errors quote input back only as a short escaped excerpt", "[config][cli][limits]") {
  TempDir dir;
  // A file that is not YAML of ours (think /etc/shadow): its first line must not be echoed.
  const fs::path secret = dir.path / "secret.txt";
  const std::string secret_line = "root:$6$SECRETSECRETSECRETSECRETSECRETSECRETSECRETSECRET";
  write(secret, secret_line + ":19000:0:99999:7:::\n");
  const fs::path includer = dir.path / "includes_secret.yaml";
  write(includer, "include: [secret.txt]\n");
  const Checked included = check(includer);
  require_refused(included, secret.string() + ":1:1:", "map keys must be plain names");
  CHECK_THAT(included.result.output,
             !Catch::Contains("SECRETSECRETSECRETSECRETSECRETSECRETSECRET"));

  const fs::path long_name = dir.path / "long_plugin.yaml";
  write(long_name, "backend: {plugin: fixture}\nrobot: {plugin: fixture}\ndetector: {plugin: " +
                       std::string(1 << 20, 'p') + "}\ncontroller: {plugin: fixture}\n");
  require_refused(check(long_name), long_name.string() + ":3:", "is not a plugin name");

  const fs::path binary = dir.path / "binary_value.yaml";
  write(binary, std::string(kSections) + "world: {rows: \"seven\\x01\\x1b[2J\"}\n");
  const Checked escaped = check(binary);
  require_refused(escaped, binary.string() + ":5:", "\\x1b");
  CHECK_THAT(escaped.result.output, !Catch::Contains("\x1b"));
}
