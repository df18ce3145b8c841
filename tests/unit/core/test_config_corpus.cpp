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

// Every condition preset in worlds/conditions/ must be includable on top of a field: it states
// what it models in a header comment, sets only its condition's keys (no plugin choice, so it
// fits any robot and backend choice of the including scenario) and passes `cropnav check` with
// worlds/tiny.yaml, and its effective configuration differs from the field's alone (a key the
// loader dropped would leave it unchanged).
TEST_CASE("every condition preset loads when included on a field", "[config][cli][worlds]") {
  const fs::path worlds = fs::path(CROPNAV_SOURCE_DIR) / "worlds";
  std::vector<fs::path> presets;
  for (const auto& entry : fs::directory_iterator(worlds / "conditions")) {
    if (entry.path().extension() == ".yaml") presets.push_back(entry.path());
  }
  std::sort(presets.begin(), presets.end());
  REQUIRE(presets.size() >= 9);
  // `check` prints the effective configuration after a header line naming the file.
  auto effective = [](const std::string& output) { return output.substr(output.find('\n') + 1); };
  const auto plain = cropnav::test::run_cropnav("check " + (worlds / "tiny.yaml").string());
  REQUIRE(plain.exit_code == 0);
  const fs::path dir = fs::temp_directory_path() / fs::unique_path("cropnav-presets-%%%%%%%%");
  fs::create_directories(dir);
  for (const auto& preset : presets) {
    INFO("preset " << preset.filename().string());
    std::ifstream in(preset.string());
    std::string first_line, line;
    std::getline(in, first_line);
    CHECK(first_line.rfind("# ", 0) == 0);
    bool names_plugin = false;
    while (std::getline(in, line)) {
      if (line.find("plugin:") != std::string::npos) names_plugin = true;
    }
    CHECK_FALSE(names_plugin);

    const fs::path scenario = dir / preset.filename();
    {
      std::ofstream out(scenario.string());
      out << "include: [" << (worlds / "tiny.yaml").string() << ", " << preset.string() << "]\n";
    }
    const auto result = cropnav::test::run_cropnav("check " + scenario.string());
    INFO("output: " << result.output);
    CHECK(result.exit_code == 0);
    CHECK(effective(result.output) != effective(plain.output));
  }
  fs::remove_all(dir);
}
