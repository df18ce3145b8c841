// Reads the CSV tables cropnav writes (summary.csv, aggregate.csv); fields are written with
// cropnav::csv_field (core/text_format.hpp).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cropnav::tools {

struct CsvTable {
  std::vector<std::string> header;             // the first record
  std::vector<std::vector<std::string>> rows;  // the others, as long as they were written

  /// Index of the header field `name`, or -1.
  int column(const std::string& name) const;
};

/// Splits CSV text into records of fields (RFC 4180: "" inside quotes is one quote, a quoted
/// field may hold commas and line breaks; \r\n and \n both end a record). Never throws.
std::vector<std::vector<std::string>> parse_csv(const std::string& text);

/// The file as a table, or nullopt when it cannot be read or is empty.
std::optional<CsvTable> read_csv_file(const std::filesystem::path& path);

}  // namespace cropnav::tools
