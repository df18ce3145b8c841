// No silent data loss, end to end: `cropnav run` and `cropnav sweep` on a full disk (a small
// tmpfs in a private mount namespace, filled so that each output in turn is the one that no
// longer fits), a sweep killed with -9 or SIGTERM and resumed, an interrupted run's video, and
// `cropnav detect` on inputs that are not whole image files.
//
// The tmpfs needs root (CI runs as root) or unprivileged user namespaces (`unshare -rm`); a
// machine with neither fails these tests with a message saying so rather than skipping them.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/videoio.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "files.hpp"
#include "process.hpp"

namespace fs = std::filesystem;
using cropnav::test::ProcessResult;
using cropnav::test::run_process;

namespace {

using cropnav::test::slurp;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / ("outputs-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string quoted(const std::string& text) { return "'" + text + "'"; }

const std::string kCropnav =
    std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR + " " + CROPNAV_BIN;
const std::string kTiny = std::string(CROPNAV_SOURCE_DIR) + "/worlds/tiny.yaml";
const std::string kLowRes =
    " --set robot.params.front_camera.width_px=320 --set robot.params.front_camera.height_px=240";
constexpr std::uintmax_t kPage = 4096;

std::uintmax_t pages_of(std::uintmax_t bytes) { return (bytes + kPage - 1) / kPage; }

/// Runs `script` (sh) in a private mount namespace with a fresh tmpfs at `mount_point` that
/// has exactly `free_bytes` (a multiple of the page size) free: the rest is a filler file.
ProcessResult on_full_disk(const fs::path& mount_point, std::uintmax_t free_bytes,
                           const std::string& script) {
  const std::uintmax_t filler_bytes = 64 * kPage;
  const std::string setup = "mount -t tmpfs -o size=" + std::to_string(filler_bytes + free_bytes) +
                            " tmpfs " + quoted(mount_point.string()) +
                            " || { echo NO-TMPFS; exit 99; }; head -c " +
                            std::to_string(filler_bytes) + " /dev/zero > " +
                            quoted((mount_point / ".filler").string()) + "; ";
  const std::string unshare = ::geteuid() == 0 ? "unshare -m" : "unshare -rm";
  std::ofstream(mount_point.string() + ".sh") << setup << script << "\n";
  ProcessResult r = run_process(unshare + " sh " + quoted(mount_point.string() + ".sh"));
  INFO(r.output);
  REQUIRE_FALSE(r.output.find("NO-TMPFS") != std::string::npos);  // see the file comment
  REQUIRE(r.exit_code != 99);
  return r;
}

/// The files a run left in DIR, in the order it writes them (pictures first, metrics.json,
/// the run's result marker, last), with their sizes.
std::vector<std::pair<std::string, std::uintmax_t>> run_files_in_write_order(const fs::path& dir) {
  std::vector<std::pair<std::string, std::uintmax_t>> files;
  for (const char* name : {"config.yaml", "camera_1_follow_row.png", "camera_2_row_end.png",
                           "camera_3_exit_row.png", "camera_4_window_shift.png", "trajectory.png",
                           "signals.png", "trajectory.csv", "events.log", "metrics.json"}) {
    REQUIRE(fs::exists(dir / name));
    files.emplace_back(name, fs::file_size(dir / name));
  }
  return files;
}

}  // namespace

TEST_CASE("run on a full disk: each output that does not fit is named, exit 3, no metrics.json",
          "[integration][outputs]") {
  const fs::path dir = fresh_dir("run-full");
  const std::string args = " run " + kTiny + kLowRes + " --quiet --out ";
  // Where it all fits: the sizes, and the order the run writes them in.
  const ProcessResult reference = run_process(kCropnav + args + (dir / "reference").string());
  INFO(reference.output);
  REQUIRE(reference.exit_code == 0);
  const auto files = run_files_in_write_order(dir / "reference");
  const fs::path disk = dir / "disk";
  std::uintmax_t before_bytes = 0;  // the pages of the files written before the one that fails
  fs::create_directories(disk);
  for (const auto& [name, size] : files) {
    INFO("the output that does not fit: " << name);
    {
      const std::string out = (disk / "run").string();
      const ProcessResult r = on_full_disk(disk, before_bytes,
                                           kCropnav + args + out + "; echo exit=$?; ls -a " + out +
                                               "; find " + out + " -size 0 -printf 'EMPTY %f\\n'");
      INFO(r.output);
      CHECK(r.output.find("exit=3\n") != std::string::npos);
      const std::string path = "'" + out + "/" + name + "'";
      const bool plot = name == "trajectory.png" || name == "signals.png";
      // The first error names the file that did not fit, and why.
      const std::string first_error = "cropnav run: error: cannot write " + path + ": ";
      const size_t at = r.output.find("cropnav run: error: ");
      REQUIRE(at != std::string::npos);
      CHECK(r.output.compare(at, first_error.size(), first_error) == 0);
      if (!plot) CHECK(r.output.find(path + ": No space left on device") != std::string::npos);
      // Nothing claims a result, nothing is left half written or empty.
      CHECK(r.output.find("\nmetrics.json\n") == std::string::npos);
      CHECK(r.output.find(".tmp-") == std::string::npos);
      CHECK(r.output.find("EMPTY ") == std::string::npos);
    }
    before_bytes += pages_of(size) * kPage;
  }
}

TEST_CASE("run --video on a full disk: the video that does not fit is named, exit 3",
          "[integration][outputs]") {
  const fs::path dir = fresh_dir("video-full");
  const std::string args = " run " + kTiny + kLowRes +
                           " --set run.max_sim_time_s=2 --no-pictures --video --quiet --out ";
  const ProcessResult reference = run_process(kCropnav + args + (dir / "reference").string());
  REQUIRE(reference.exit_code == 1);  // the time limit
  const std::uintmax_t config_bytes = pages_of(fs::file_size(dir / "reference" / "config.yaml"));
  const std::uintmax_t video_pages = pages_of(fs::file_size(dir / "reference" / "camera.avi"));
  REQUIRE(video_pages > 4);
  const fs::path disk = dir / "disk";
  fs::create_directories(disk);
  const std::string out = (disk / "run").string();
  const ProcessResult r = on_full_disk(disk, (config_bytes + video_pages / 2) * kPage,
                                       kCropnav + args + out + "; echo exit=$?; ls -a " + out);
  INFO(r.output);
  CHECK(r.output.find("exit=3\n") != std::string::npos);
  CHECK(r.output.find("cropnav run: error: cannot write '" + out + "/camera.avi': ") !=
        std::string::npos);
  CHECK(r.output.find("\ncamera.avi\n") == std::string::npos);
  CHECK(r.output.find("\nmetrics.json\n") == std::string::npos);
  CHECK(r.output.find(".tmp-") == std::string::npos);
}

namespace {

fs::path write_sweep(const fs::path& dir, int seeds) {
  std::ofstream out(dir / "sweep.yaml");
  out << "scenario: " << kTiny << "\nseeds: [";
  for (int i = 0; i < seeds; ++i) out << (i ? ", " : "") << i;
  out << "]\nset:\n  robot.params.front_camera.width_px: 320\n"
         "  robot.params.front_camera.height_px: 240\n";
  return dir / "sweep.yaml";
}

/// The bytes (in whole pages) of every file under `dir` that the runs themselves write (each
/// run's report.html page is written with the sweep's report, after the tables).
std::uintmax_t pages_under(const fs::path& dir) {
  std::uintmax_t pages = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != "report.html")
      pages += pages_of(e.file_size());
  return pages;
}

int data_rows(const std::string& csv) {
  return static_cast<int>(std::count(csv.begin(), csv.end(), '\n')) - 1;
}

}  // namespace

TEST_CASE("sweep on a full disk: exit 3, the file named, no 'sweep done', no empty tables",
          "[integration][outputs][sweep]") {
  const fs::path dir = fresh_dir("sweep-full");
  const fs::path sweep = write_sweep(dir, 2);
  const std::string args = " sweep " + sweep.string() + " --jobs 1 --out ";
  const ProcessResult reference = run_process(kCropnav + args + (dir / "reference").string());
  INFO(reference.output);
  REQUIRE(reference.exit_code == 0);
  const std::uintmax_t run_pages = pages_under(dir / "reference" / "runs");
  const fs::path disk = dir / "disk";
  fs::create_directories(disk);
  const std::string out = (disk / "sweep").string();
  const std::string show = "; echo exit=$?; ls -a " + out + "; find " + out +
                           " -size 0 -name '*.csv' -printf 'EMPTY %f\\n'";

  {
    INFO("nothing fits: the first run's command.txt is named");
    const ProcessResult r = on_full_disk(disk, 0, kCropnav + args + out + show);
    INFO(r.output);
    CHECK(r.output.find("exit=3\n") != std::string::npos);
    CHECK(r.output.find("cannot write '" + out + "/runs/run_0000/command.txt': No space left") !=
          std::string::npos);
    CHECK(r.output.find("sweep done") == std::string::npos);
  }
  {
    INFO("the runs fit, the tables do not: summary.csv is named and not left empty");
    const ProcessResult r = on_full_disk(disk, run_pages * kPage, kCropnav + args + out + show);
    INFO(r.output);
    CHECK(r.output.find("exit=3\n") != std::string::npos);
    CHECK(r.output.find("cannot write '" + out + "/summary.csv': No space left on device") !=
          std::string::npos);
    CHECK(r.output.find("sweep done") == std::string::npos);
    CHECK(r.output.find("\nsummary.csv\n") == std::string::npos);
    CHECK(r.output.find("EMPTY ") == std::string::npos);
  }
  {
    INFO("the last exit_code does not fit: reported, and the resume says it runs it again");
    // Room for everything but the last page: the last run's exit_code.
    const ProcessResult r = on_full_disk(
        disk, (run_pages - 1) * kPage,
        kCropnav + args + out + show + "; rm " + quoted((disk / ".filler").string()) + "; " +
            kCropnav + args + out + "; echo resumed=$?; cat " + out + "/summary.csv");
    INFO(r.output);
    CHECK(r.output.find("exit=3\n") != std::string::npos);
    CHECK(r.output.find("cannot write '" + out + "/runs/run_0001/exit_code': No space left") !=
          std::string::npos);
    CHECK(r.output.find("run_0001 ended with exit code 0 but the sweep could not record it") !=
          std::string::npos);
    CHECK(r.output.find("1 runs were started before but have no result") != std::string::npos);
    CHECK(r.output.find("resumed=0\n") != std::string::npos);
    CHECK(r.output.find("\nrun_0000,0,true,") != std::string::npos);
    CHECK(r.output.find("\nrun_0001,1,true,") != std::string::npos);
  }
}

namespace {

pid_t start_sweep(const fs::path& sweep, const fs::path& out, int jobs) {
  const std::string log = out.string() + ".log";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("CROPNAV_PLUGIN_PATH", CROPNAV_PLUGIN_DIR, 1);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
    }
    const std::string jobs_text = std::to_string(jobs);
    ::execl(CROPNAV_BIN, CROPNAV_BIN, "sweep", sweep.c_str(), "--jobs", jobs_text.c_str(), "--out",
            out.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

/// Waits (at most a minute) until `file` exists; false when `pid` ended before.
bool wait_for(const fs::path& file, pid_t pid) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(file) && std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return fs::exists(file);
}

int wait_exit(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

/// The run folders whose lock some process still holds (a run still alive).
std::vector<std::string> locked_run_folders(const fs::path& out) {
  std::vector<std::string> locked;
  if (!fs::exists(out / "runs")) return locked;
  for (const auto& e : fs::directory_iterator(out / "runs")) {
    const int fd = ::open((e.path() / ".lock").c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) locked.push_back(e.path().filename().string());
    ::close(fd);
  }
  return locked;
}

/// Every file under `dir` with its size and modification time.
std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> snapshot(const fs::path& dir) {
  std::map<std::string, std::pair<std::uintmax_t, fs::file_time_type>> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files[e.path().string()] = {e.file_size(), e.last_write_time()};
  return files;
}

void check_complete_summary(const fs::path& out, int runs) {
  const std::string summary = slurp(out / "summary.csv");
  INFO(summary);
  CHECK(data_rows(summary) == runs);
  std::set<std::string> names;
  std::istringstream lines(summary);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) names.insert(line.substr(0, line.find(',')));
  CHECK(static_cast<int>(names.size()) == runs);        // no run twice
  CHECK(summary.find(",false,") == std::string::npos);  // every run completed
}

}  // namespace

TEST_CASE("sweep killed with -9: its runs stop at once, the resume redoes them, no row twice",
          "[integration][outputs][sweep]") {
  const fs::path dir = fresh_dir("sweep-kill9");
  const fs::path sweep = write_sweep(dir, 4);
  const fs::path out = dir / "out";
  const pid_t pid = start_sweep(sweep, out, 2);
  REQUIRE(pid > 0);
  // Mid-way: the first run has finished, others are running.
  REQUIRE(wait_for(out / "runs" / "run_0000" / "exit_code", pid));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, SIGKILL);
  CHECK(wait_exit(pid) == 128 + SIGKILL);
  // The runs die with the sweep: within a second no run folder is held, nothing changes.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  CHECK(locked_run_folders(out).empty());
  const auto before = snapshot(out);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  CHECK(snapshot(out) == before);

  const ProcessResult resumed =
      run_process(kCropnav + " sweep " + sweep.string() + " --jobs 2 --out " + out.string());
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  CHECK(resumed.output.find("runs were started before but have no result") != std::string::npos);
  check_complete_summary(out, 4);
}

TEST_CASE("sweep resume: a folder an old run still holds is not cleared under it",
          "[integration][outputs][sweep]") {
  const fs::path dir = fresh_dir("sweep-stale");
  const fs::path sweep = write_sweep(dir, 1);
  const fs::path out = dir / "out";
  const fs::path run_dir = out / "runs" / "run_0000";
  fs::create_directories(run_dir);
  // A stray process of an earlier run: its own process group, holding the folder's lock,
  // whose group the lock file names (as the sweep writes it).
  const pid_t stray = ::fork();
  if (stray == 0) {
    ::setpgid(0, 0);
    const int fd = ::open((run_dir / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
    const std::string group = std::to_string(::getpid()) + "\n";
    if (::write(fd, group.data(), group.size()) < 0) ::_exit(1);
    ::flock(fd, LOCK_EX);  // after the write: whoever sees the lock finds the group
    ::pause();
    ::_exit(0);
  }
  REQUIRE(stray > 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (locked_run_folders(out).empty() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  REQUIRE(locked_run_folders(out) == std::vector<std::string>{"run_0000"});
  const ProcessResult r =
      run_process(kCropnav + " sweep " + sweep.string() + " --out " + out.string());
  INFO(r.output);
  // The sweep killed the stale group before reusing the folder, then ran the run.
  CHECK(wait_exit(stray) == 128 + SIGKILL);
  CHECK(r.exit_code == 0);
  check_complete_summary(out, 1);
}

TEST_CASE("sweep stopped by SIGTERM: runs killed, finished ones kept, exit 143, resumable",
          "[integration][outputs][sweep]") {
  const fs::path dir = fresh_dir("sweep-term");
  const fs::path sweep = write_sweep(dir, 3);
  const fs::path out = dir / "out";
  const pid_t pid = start_sweep(sweep, out, 1);
  REQUIRE(pid > 0);
  REQUIRE(wait_for(out / "runs" / "run_0001" / "config.yaml", pid));
  ::kill(pid, SIGTERM);
  CHECK(wait_exit(pid) == 143);
  INFO(slurp(out.string() + ".log"));
  CHECK(slurp(out.string() + ".log").find("interrupted; finished runs are kept") !=
        std::string::npos);
  CHECK(slurp(out / "runs" / "run_0000" / "exit_code") == "0\n");
  CHECK_FALSE(fs::exists(out / "runs" / "run_0001"));  // unfinished: discarded
  CHECK(locked_run_folders(out).empty());
  const ProcessResult resumed =
      run_process(kCropnav + " sweep " + sweep.string() + " --out " + out.string());
  INFO(resumed.output);
  REQUIRE(resumed.exit_code == 0);
  CHECK(resumed.output.find("3 runs (1 already done)") != std::string::npos);
  check_complete_summary(out, 3);
}

TEST_CASE("run --video stopped by SIGINT: the video is closed, whole and readable",
          "[integration][outputs]") {
  const fs::path dir = fresh_dir("video-sigint");
  const fs::path out = dir / "run";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("CROPNAV_PLUGIN_PATH", CROPNAV_PLUGIN_DIR, 1);
    const int fd = ::open((dir / "log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    ::execl(CROPNAV_BIN, CROPNAV_BIN, "run", kTiny.c_str(), "--out", out.c_str(), "--quiet",
            "--video", "--no-pictures", "--set", "world.field.row_length_m=40", "--set",
            "robot.params.front_camera.width_px=320", "--set",
            "robot.params.front_camera.height_px=240", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  REQUIRE(pid > 0);
  // The video is written aside under a temporary name while the run goes on.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool started = false;
  while (!started && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(out))
      for (const auto& e : fs::directory_iterator(out))
        started = started || (e.path().extension() == ".avi" && e.file_size() > 200000);
  }
  REQUIRE(started);
  ::kill(pid, SIGINT);
  CHECK(wait_exit(pid) == 130);
  INFO(slurp(dir / "log"));
  REQUIRE(fs::exists(out / "camera.avi"));
  cv::VideoCapture video((out / "camera.avi").string());
  REQUIRE(video.isOpened());
  const int frames = static_cast<int>(video.get(cv::CAP_PROP_FRAME_COUNT));
  CHECK(frames > 10);
  int read = 0;
  cv::Mat frame;
  while (video.read(frame) && !frame.empty()) ++read;
  CHECK(read == frames);
  CHECK(frame.empty());
  for (const auto& e : fs::directory_iterator(out))
    CHECK(e.path().filename().string().find(".tmp-") == std::string::npos);
}

namespace {

ProcessResult detect(const std::string& args) {
  return run_process(kCropnav + " detect --detector exg " + args);
}

const std::string kCrbdImage =
    std::string(CROPNAV_SHARED_DATA_DIR) + "/real_rows/crbd/images/crop_row_001.JPG";

}  // namespace

TEST_CASE("detect: cut-off images, directories and FIFOs are refused, named as such",
          "[integration][outputs][detect]") {
  const fs::path dir = fresh_dir("detect-inputs");
  REQUIRE(fs::exists(kCrbdImage));
  const std::string jpeg = slurp(kCrbdImage);
  std::ofstream(dir / "whole.jpg", std::ios::binary) << jpeg;
  std::ofstream(dir / "cut.jpg", std::ios::binary) << jpeg.substr(0, jpeg.size() * 2 / 3);
  // A whole PNG, from the detector's own overlay, and a copy without its last chunk.
  const ProcessResult whole =
      detect(quoted((dir / "whole.jpg").string()) + " --overlay " + (dir / "png").string());
  INFO(whole.output);
  REQUIRE(whole.exit_code == 0);
  const std::string png = slurp(dir / "png" / "whole.png");
  REQUIRE(png.size() > 1000);
  std::ofstream(dir / "cut.png", std::ios::binary) << png.substr(0, png.size() - 12);
  fs::create_directories(dir / "folder.png");
  REQUIRE(::mkfifo((dir / "fifo.jpg").c_str(), 0644) == 0);

  const std::map<std::string, std::string> expected = {
      {"cut.jpg", "truncated JPEG: no end-of-image marker (FF D9) at the end"},
      {"cut.png", "truncated PNG: it does not end with the IEND chunk"},
      {"folder.png", "is a directory, expected an image file"},
      {"fifo.jpg", "not a regular file (a FIFO, socket or device), expected an image file"},
      {"missing.png", "no such file"}};
  for (const auto& [name, message] : expected) {
    INFO(name);
    // timeout: a FIFO must never block the command.
    const ProcessResult r =
        run_process(std::string("CROPNAV_PLUGIN_PATH=") + CROPNAV_PLUGIN_DIR + " timeout 20 " +
                    CROPNAV_BIN + " detect --detector exg " + quoted((dir / name).string()));
    INFO(r.output);
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("image '" + (dir / name).string() + "': " + message) != std::string::npos);
  }
  // The whole JPEG still passes.
  CHECK(detect(quoted((dir / "whole.jpg").string())).exit_code == 0);
}

TEST_CASE("detect: overlays that would share a name are refused before anything is written",
          "[integration][outputs][detect]") {
  const fs::path dir = fresh_dir("detect-clash");
  const std::string jpeg = slurp(kCrbdImage);
  std::ofstream(dir / "a.jpg", std::ios::binary) << jpeg;
  fs::create_directories(dir / "other");
  std::ofstream(dir / "other" / "a.jpg", std::ios::binary) << jpeg;
  REQUIRE(detect((dir / "a.jpg").string() + " --overlay " + (dir / "ov").string()).exit_code == 0);
  fs::copy_file(dir / "ov" / "a.png", dir / "a.png");
  fs::remove_all(dir / "ov");
  for (const std::string& second : {(dir / "a.png").string(), (dir / "other" / "a.jpg").string()}) {
    INFO(second);
    const ProcessResult r =
        detect((dir / "a.jpg").string() + " " + second + " --overlay " + (dir / "ov").string());
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("would both write the overlay '" + (dir / "ov" / "a.png").string() + "'") !=
          std::string::npos);
    CHECK_FALSE(fs::exists(dir / "ov"));
  }
}

TEST_CASE("detect: a JSON file or overlay that can not be written is named, exit 3",
          "[integration][outputs][detect]") {
  const fs::path dir = fresh_dir("detect-full");
  std::ofstream(dir / "a.jpg", std::ios::binary) << slurp(kCrbdImage);
  ProcessResult r = detect((dir / "a.jpg").string() + " --json /dev/full");
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK(r.output.find("cannot write '/dev/full': No space left on device") != std::string::npos);
  fs::create_directories(dir / "ov" / "a.png");  // a folder where the overlay should go
  r = detect((dir / "a.jpg").string() + " --overlay " + (dir / "ov").string());
  INFO(r.output);
  CHECK(r.exit_code == 3);
  CHECK(r.output.find("cannot write '" + (dir / "ov" / "a.png").string() + "'") !=
        std::string::npos);
}
