// Every malformed scenario in scenarios/bad/ must make `cropnav check` exit 2 with one message
// that names the file and line (or the --set that caused it) and the offending key. Each file
// states what to expect in its header: `# expect-key:`, `# expect-line:` (0 = from --set),
// optional `# expect-text:` and `# args:`.
#include <boost/filesystem.hpp>
#include <catch2/catch.hpp>
#include <fstream>

#include "process.hpp"

namespace fs = boost::filesystem;

namespace {
struct Expectation {
  std::string key, text, args;
  int line = -1;
};

Expectation read_expectation(const fs::path& file) {
  Expectation e;
  std::ifstream in(file.string());
  std::string line;
  auto value = [&](const std::string& tag) { return line.substr(tag.size()); };
  while (std::getline(in, line) && line.rfind("#", 0) == 0) {
    if (line.rfind("# expect-key: ", 0) == 0) e.key = value("# expect-key: ");
    if (line.rfind("# expect-line: ", 0) == 0) e.line = std::stoi(value("# expect-line: "));
    if (line.rfind("# expect-text: ", 0) == 0) e.text = value("# expect-text: ");
    if (line.rfind("# args: ", 0) == 0) e.args = value("# args: ");
  }
  return e;
}
}  // namespace

TEST_CASE("every malformed scenario is refused with exit 2, file:line and key", "[config][cli]") {
  const fs::path dir = fs::path(CROPNAV_CORE_TEST_DIR) / "scenarios" / "bad";
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 15);
  for (const auto& file : files) {
    const Expectation e = read_expectation(file);
    INFO("scenario " << file.filename().string());
    REQUIRE_FALSE(e.key.empty());
    REQUIRE(e.line >= 0);
    const auto result = cropnav::test::run_cropnav("check " + file.string() + " " + e.args);
    INFO("output: " << result.output);
    CHECK(result.exit_code == 2);
    if (e.line > 0) {
      CHECK_THAT(result.output,
                 Catch::Contains(file.string() + ":" + std::to_string(e.line) + ":"));
    } else {
      CHECK_THAT(result.output, Catch::Contains("--set"));
    }
    CHECK_THAT(result.output, Catch::Contains(e.key));
    if (!e.text.empty()) CHECK_THAT(result.output, Catch::Contains(e.text));
    // One clear message: a single error line, no stack of them.
    CHECK(std::count(result.output.begin(), result.output.end(), '\n') == 1);
  }
}
