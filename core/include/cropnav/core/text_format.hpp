// Text escaping and number formatting for the files cropnav writes: metrics.json, the sweep
// tables (CSV), reports (HTML), detection JSON lines. One definition each, so every writer and
// the flat JSON reader agree. Pure functions; never throw except std::bad_alloc.
#pragma once

#include <string>
#include <string_view>

namespace cropnav {

/// A JSON string literal with its quotes: `"`, `\` and control characters escaped (\n, \t, \r
/// by name, others as \u00XX). Bytes >= 0x80 pass through (UTF-8 stays UTF-8).
std::string json_quote(std::string_view text);

/// A number with up to `significant_digits` significant digits and no trailing zeros
/// ("0.1", "62.5", "1e-07"); non-finite values as "nan", "inf", "-inf".
std::string format_number(double value, int significant_digits = 10);

/// A JSON number (format_number with 10 significant digits); non-finite values as `null`.
std::string json_number(double value);

/// A CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break, with
/// quotes doubled; otherwise as it is.
std::string csv_field(std::string_view text);

/// HTML text and attribute values: & < > " escaped.
std::string html_escape(std::string_view text);

}  // namespace cropnav
