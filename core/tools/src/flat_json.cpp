#include "cropnav/tools/flat_json.hpp"

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace cropnav::tools {
namespace {

struct Cursor {
  const std::string& text;
  size_t pos = 0;
  void skip_space() {
    while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
  }
  bool eat(char c) {
    skip_space();
    if (pos < text.size() && text[pos] == c) {
      ++pos;
      return true;
    }
    return false;
  }
};

bool read_string(Cursor& c, std::string& out) {
  if (!c.eat('"')) return false;
  out.clear();
  while (c.pos < c.text.size()) {
    const char ch = c.text[c.pos++];
    if (ch == '"') return true;
    if (ch == '\\' && c.pos < c.text.size()) {
      const char esc = c.text[c.pos++];
      switch (esc) {
        case 'n':
          out += '\n';
          break;
        case 't':
          out += '\t';
          break;
        case 'r':
          out += '\r';
          break;
        case 'u': {
          // cropnav writes \u only for control characters (json_quote); others become '?'.
          const std::string hex = c.text.substr(c.pos, 4);
          c.pos += 4;
          char* end = nullptr;
          const long code = std::strtol(hex.c_str(), &end, 16);
          out += (hex.size() == 4 && end == hex.c_str() + 4 && code < 0x80)
                     ? static_cast<char>(code)
                     : '?';
          break;
        }
        default:
          out += esc;
      }
      continue;
    }
    out += ch;
  }
  return false;
}

}  // namespace

bool parse_flat_json(const std::string& text, std::map<std::string, std::string>& values,
                     std::string& error) {
  Cursor c{text};
  if (!c.eat('{')) {
    error = "expected '{' at the start";
    return false;
  }
  if (c.eat('}')) return true;
  do {
    std::string key, value;
    if (!read_string(c, key)) {
      error = "expected a quoted key at offset " + std::to_string(c.pos);
      return false;
    }
    if (!c.eat(':')) {
      error = "expected ':' after key '" + key + "'";
      return false;
    }
    c.skip_space();
    if (c.pos < text.size() && text[c.pos] == '"') {
      if (!read_string(c, value)) {
        error = "unterminated string for key '" + key + "'";
        return false;
      }
    } else {
      const size_t start = c.pos;
      while (c.pos < text.size() && text[c.pos] != ',' && text[c.pos] != '}' &&
             !std::isspace(static_cast<unsigned char>(text[c.pos]))) {
        if (text[c.pos] == '{' || text[c.pos] == '[') {
          error = "nested value for key '" + key + "' (only flat objects are read)";
          return false;
        }
        ++c.pos;
      }
      value = text.substr(start, c.pos - start);
      if (value.empty()) {
        error = "missing value for key '" + key + "'";
        return false;
      }
    }
    values[key] = value;
  } while (c.eat(','));
  if (!c.eat('}')) {
    error = "expected ',' or '}' at offset " + std::to_string(c.pos);
    return false;
  }
  return true;
}

bool read_flat_json_file(const std::string& path, std::map<std::string, std::string>& values,
                         std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = path + ": can not be read";
    return false;
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (!parse_flat_json(buffer.str(), values, error)) {
    error = path + ": " + error;
    return false;
  }
  return true;
}

}  // namespace cropnav::tools
