#include <catch2/catch.hpp>
#include <regex>

#include "process.hpp"

using cropnav::test::run_cropnav;

TEST_CASE("cropnav --help lists the commands; unknown commands are usage errors", "[cli]") {
  const auto help = run_cropnav("--help");
  CHECK(help.exit_code == 0);
  CHECK_THAT(help.output, Catch::Contains("plugins") && Catch::Contains("check"));
  const auto none = run_cropnav("");
  CHECK(none.exit_code == 2);
  const auto unknown = run_cropnav("frobnicate");
  CHECK(unknown.exit_code == 2);
  CHECK_THAT(unknown.output, Catch::Contains("unknown command 'frobnicate'"));
}

TEST_CASE("every command answers --help with exit 0 and bad options with exit 2", "[cli]") {
  for (const std::string command : {"plugins", "check", "run", "render", "detect", "eval-rows",
                                    "sweep", "report", "drive", "replay"}) {
    INFO(command);
    const auto help = run_cropnav(command + " --help");
    CHECK(help.exit_code == 0);
    CHECK_THAT(help.output, Catch::Contains("usage: cropnav " + command));
    const auto bad = run_cropnav(command + " --no-such-option");
    CHECK(bad.exit_code == 2);
  }
}

TEST_CASE("cropnav plugins prints the table and the refused libraries", "[cli]") {
  const auto result = run_cropnav("plugins");
  CHECK(result.exit_code == 0);
  CHECK_THAT(result.output, Catch::Contains("KIND") && Catch::Contains("detector") &&
                                Catch::Contains("libcropnav_detector_fixture.so") &&
                                Catch::Contains("refused libraries") &&
                                Catch::Contains("ABI version mismatch"));
}

TEST_CASE("cropnav plugins --params prints name, type, default, unit, range, doc", "[cli]") {
  const auto result = run_cropnav("plugins --params fixture --kind detector");
  CHECK(result.exit_code == 0);
  CHECK_THAT(result.output,
             Catch::Contains("threshold") && Catch::Contains("double") &&
                 Catch::Contains("[0.0, 255.0]") && Catch::Contains("minimum brightness") &&
                 Catch::Contains("morph.kernel_px") && Catch::Contains("fast|exact"));
  const auto ambiguous = run_cropnav("plugins --params fixture");
  CHECK(ambiguous.exit_code == 2);
  CHECK_THAT(ambiguous.output, Catch::Contains("--kind"));
  const auto backend = run_cropnav("plugins --params fixture --kind backend");
  CHECK_THAT(backend.output, Catch::Contains("world") && Catch::Contains("terrain.amplitude_m"));
  // Int bounds print as ints; every column is at least two spaces from the next.
  CHECK_THAT(backend.output, Catch::Contains("[1, 1000]") && !Catch::Contains("[1.0, 1000.0]"));
  CHECK(std::regex_search(backend.output,
                          std::regex("\n  terrain\\.amplitude_m  +double  +0\\.0  +m  +"
                                     "\\[0\\.0, 1\\.0\\]  +terrain noise\n")));
  const auto missing = run_cropnav("plugins --params nothing_like_this");
  CHECK(missing.exit_code == 2);
}

TEST_CASE("cropnav check prints the effective configuration with defaults", "[cli]") {
  const std::string file = std::string(CROPNAV_CORE_TEST_DIR) + "/scenarios/good.yaml";
  const auto result = run_cropnav("check " + file + " --set detector.params.threshold=99");
  CHECK(result.exit_code == 0);
  CHECK_THAT(result.output, Catch::Contains("threshold: 99.0") &&
                                Catch::Contains("min_area_px: 4") &&
                                Catch::Contains("control_rate_hz: 20.0") && Catch::Contains("OK"));
  const auto missing = run_cropnav("check /no/such/file.yaml");
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.output, Catch::Contains("/no/such/file.yaml") && Catch::Contains("not found"));
}

TEST_CASE("a scenario naming a broken plugin exits 1 naming the library", "[cli]") {
  const std::string file = std::string(CROPNAV_CORE_TEST_DIR) + "/scenarios/good.yaml";
  const auto result = run_cropnav("check " + file + " --set detector.plugin=missing_factory");
  CHECK(result.exit_code == 1);
  CHECK_THAT(result.output, Catch::Contains("libcropnav_detector_missing_factory.so") &&
                                Catch::Contains("missing factory"));
}
