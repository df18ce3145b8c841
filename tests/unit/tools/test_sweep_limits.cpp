// Sweep files at and past their bounds: seeds, ranges, grid size, duplicate keys, odd files.
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <filesystem>

#include "cropnav/core/config.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/sweep.hpp"

using namespace cropnav;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / ("tools-sweep-limits-" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string load_error_of(const fs::path& file) {
  try {
    tools::load_sweep(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string load_error(const std::string& body) {
  const fs::path file = scratch("error") / "sweep.yaml";
  tools::write_text_file(file, body);
  return load_error_of(file);
}

}  // namespace

TEST_CASE("tools: sweep files: values a run could not take are refused at load",
          "[tools][sweep][limits]") {
  CHECK_THAT(load_error("scenario: a.yaml\nseeds: [0, 4294967296]\n"),
             Catch::Contains("sweep.yaml:2:12: seeds: expected integers 0..4294967295") &&
                 Catch::Contains("'4294967296'"));
  CHECK_THAT(load_error("scenario: a.yaml\nseeds: {from: 4294967290, to: 4294967300}\n"),
             Catch::Contains("seeds: expected integers 0..4294967295"));
  CHECK(load_error("scenario: a.yaml\nseeds: [0, 4294967295]\n") == "(no error)");
  CHECK_THAT(load_error("scenario: a.yaml\nscenario: b.yaml\n"),
             Catch::Contains("sweep.yaml:2:1: scenario: duplicate key"));
  CHECK_THAT(load_error("scenario: a.yaml\ngrid:\n  x.y: {from: .nan, to: 1}\n"),
             Catch::Contains("sweep.yaml:3:15: grid.x.y.from: expected a number"));
  CHECK_THAT(load_error("scenario: a.yaml\ngrid:\n  x.y: {from: 0, to: 1e300, step: 1e-300}\n"),
             Catch::Contains("sweep.yaml:3:8: grid.x.y: range has too many values"));
  CHECK_THAT(load_error("scenario: a.yaml\ngrid:\n  x.y: {from: -1e308, to: 1e308}\n"),
             Catch::Contains("grid.x.y: range has too many values"));
}

TEST_CASE("tools: sweep files: the grid's size is bounded", "[tools][sweep][limits]") {
  // Each axis alone is allowed; together with the seeds they make 1e5 * 1e3 * 1e3 runs.
  CHECK_THAT(load_error("scenario: a.yaml\nseeds: {from: 0, to: 99999}\n"
                        "grid:\n  a.b: {from: 1, to: 1000}\n  c.d: {from: 1, to: 1000}\n"),
             Catch::Contains("sweep.yaml: grid: 1e+11 runs") &&
                 Catch::Contains("more than 100000 allowed"));
  CHECK(load_error("scenario: a.yaml\nseeds: [0, 1]\ngrid:\n  a.b: {from: 1, to: 1000}\n") ==
        "(no error)");
}

TEST_CASE("tools: sweep files: one document of a regular file", "[tools][sweep][limits]") {
  CHECK_THAT(load_error("scenario: a.yaml\n---\nseeds: [1]\n"),
             Catch::Contains("sweep.yaml:3:1: more than one YAML document"));
  // yaml-cpp 0.7's LoadAll looped forever, allocating, on this stream (found by fuzz_sweep).
  CHECK_THAT(load_error(",&N"),
             Catch::Contains("sweep.yaml:1:1: YAML syntax error: unexpected ','"));
  const fs::path fifo = scratch("fifo") / "sweep.fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THAT(load_error_of(fifo), Catch::Contains("sweep.fifo: not a regular file"));
}
