// The text helpers every cropnav file goes through: JSON/CSV/HTML escaping and numbers (core),
// the flat JSON and CSV readers and the checked file writer (tools). Written text must read
// back as it was.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "cropnav/core/text_format.hpp"
#include "cropnav/tools/csv.hpp"
#include "cropnav/tools/files.hpp"
#include "cropnav/tools/flat_json.hpp"

using namespace cropnav;
namespace fs = std::filesystem;

TEST_CASE("tools: flat JSON objects are read; nesting and junk are refused", "[tools][json]") {
  std::map<std::string, std::string> values;
  std::string error;
  REQUIRE(tools::parse_flat_json(
      R"({"completed": true, "stop_reason": "time limit \"x\"", "visited_pct": 87.5, "n": -3})",
      values, error));
  CHECK(values.at("completed") == "true");
  CHECK(values.at("stop_reason") == "time limit \"x\"");
  CHECK(values.at("visited_pct") == "87.5");
  CHECK(values.at("n") == "-3");
  values.clear();
  CHECK(tools::parse_flat_json("{}", values, error));
  CHECK(values.empty());
  CHECK_FALSE(tools::parse_flat_json(R"({"a": {"b": 1}})", values, error));
  CHECK_THAT(error, Catch::Contains("nested"));
  CHECK_FALSE(tools::parse_flat_json(R"({"a": 1)", values, error));
  CHECK_FALSE(tools::parse_flat_json("[1, 2]", values, error));
  CHECK_FALSE(tools::read_flat_json_file("/no/such/metrics.json", values, error));
  CHECK_THAT(error, Catch::Contains("/no/such/metrics.json"));
}

TEST_CASE("tools: json_quote escapes what JSON needs and the flat reader gets the text back",
          "[tools][json]") {
  const std::string nasty = "a \"quoted\" back\\slash\nnew line\ttab\r\x01 end";
  const std::string quoted = json_quote(nasty);
  CHECK(quoted == "\"a \\\"quoted\\\" back\\\\slash\\nnew line\\ttab\\r\\u0001 end\"");
  std::map<std::string, std::string> values;
  std::string error;
  REQUIRE(tools::parse_flat_json("{\"k\": " + quoted + "}", values, error));
  CHECK(values.at("k") == nasty);
  CHECK(json_quote("grün") == "\"grün\"");  // UTF-8 passes through
}

TEST_CASE("tools: numbers: ten significant digits, JSON null for non-finite values",
          "[tools][json]") {
  CHECK(format_number(0.1) == "0.1");
  CHECK(format_number(62.5) == "62.5");
  CHECK(format_number(0.2 + 0.05 * 3) == "0.35");  // grid values without binary noise
  CHECK(format_number(1.0 / 3.0) == "0.3333333333");
  CHECK(format_number(1.0 / 3.0, 3) == "0.333");
  CHECK(format_number(NAN) == "nan");
  CHECK(json_number(12.25) == "12.25");
  CHECK(json_number(NAN) == "null");
  CHECK(json_number(-INFINITY) == "null");
}

TEST_CASE(
    "tools: CSV fields round-trip through the reader, commas, quotes and line breaks included",
    "[tools][csv]") {
  const std::vector<std::string> fields = {"plain", "a,b", "say \"hi\"", "two\nlines", ""};
  std::string line;
  for (size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) line += ',';
    line += csv_field(fields[i]);
  }
  CHECK(csv_field("plain") == "plain");
  CHECK(csv_field("a,b") == "\"a,b\"");
  const auto records = tools::parse_csv("h1,h2,h3,h4,h5\r\n" + line + "\n");
  REQUIRE(records.size() == 2);
  CHECK(records[1] == fields);
  CHECK(tools::parse_csv("").empty());
}

TEST_CASE("tools: html_escape leaves no markup", "[tools]") {
  CHECK(html_escape("<a href=\"x\">R&D</a>") == "&lt;a href=&quot;x&quot;&gt;R&amp;D&lt;/a&gt;");
}

TEST_CASE("tools: write_text_file writes exactly the text or says which file failed", "[tools]") {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / "tools-files";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const char raw[] = "line 1\nline 2 with a NUL \0 inside\n";
  const std::string text(raw, sizeof raw - 1);
  tools::write_text_file(dir / "out.txt", text);
  CHECK(tools::read_text_file(dir / "out.txt") == text);
  tools::write_text_file(dir / "out.txt", "short");  // replaces, does not append
  CHECK(tools::read_text_file(dir / "out.txt") == std::string("short"));
  CHECK_FALSE(tools::read_text_file(dir / "missing.txt").has_value());
  CHECK_THROWS_WITH(tools::write_text_file(dir / "no" / "such" / "dir.txt", "x"),
                    Catch::Contains("no/such/dir.txt"));
  if (fs::exists("/dev/full")) {
    // A full disk shows up at close, not at the write: it must still be an error.
    CHECK_THROWS_WITH(tools::write_text_file("/dev/full", std::string(1 << 16, 'x')),
                      Catch::Contains("/dev/full"));
  }
}

TEST_CASE("tools: a failed write leaves neither a temporary nor the old file behind",
          "[tools][outputs]") {
  const fs::path dir = fs::path(CROPNAV_BINARY_DIR) / "tests" / "tools-files-aside";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Written aside and renamed: the folder holds only the finished file.
  tools::write_text_file(dir / "metrics.json", "{}\n", tools::Durability::kDurable);
  CHECK(tools::read_text_file(dir / "metrics.json") == std::string("{}\n"));
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  CHECK(names == std::vector<std::string>{"metrics.json"});
  // The temporary name keeps the folder and the extension (OpenCV and gnuplot pick the
  // format from it), hidden and unique.
  const fs::path a = tools::temporary_name_for(dir / "camera.avi");
  CHECK(a.parent_path() == dir);
  CHECK(a.extension() == ".avi");
  CHECK(a.filename().string().rfind(".camera.tmp-", 0) == 0);
  CHECK(tools::temporary_name_for(dir / "camera.avi") != a);
  // A special file is written in place, never renamed over.
  CHECK_THROWS_WITH(tools::write_text_file("/dev/full", "x"),
                    Catch::Contains("cannot write '/dev/full': No space left on device"));
  CHECK(fs::is_character_file("/dev/full"));
  CHECK_THROWS_AS(tools::write_text_file(dir, "a folder"), tools::OutputError);
  CHECK(fs::is_directory(dir));
  tools::write_text_file("/dev/null", "discarded");
  CHECK(fs::is_character_file("/dev/null"));
}
