#include "cropnav/tools/gnuplot.hpp"

#include <boost/filesystem.hpp>
#include <cstdlib>
#include <fstream>

namespace cropnav::tools {

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

bool run_gnuplot(const std::string& script, std::string& error) {
  namespace fs = boost::filesystem;
  if (!gnuplot_available()) {
    error = "gnuplot not found (install gnuplot-nox); plots skipped";
    return false;
  }
  const fs::path file = fs::temp_directory_path() / fs::unique_path("cropnav-plot-%%%%%%%%.gp");
  {
    std::ofstream out(file.string());
    if (!out) {
      error = "can not write " + file.string();
      return false;
    }
    out << script;
  }
  const fs::path log = file.string() + ".log";
  const int status =
      std::system(("gnuplot " + file.string() + " >" + log.string() + " 2>&1").c_str());
  if (status != 0) {
    std::ifstream in(log.string());
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    error = "gnuplot failed: " + text.substr(0, 400);
  }
  boost::system::error_code ignored;
  fs::remove(file, ignored);
  fs::remove(log, ignored);
  return status == 0;
}

std::string gnuplot_quote(const std::string& path) {
  std::string quoted = "'";
  for (char c : path) {
    if (c == '\'')
      quoted += "''";  // gnuplot doubles single quotes inside '...'
    else
      quoted += c;
  }
  return quoted + "'";
}

}  // namespace cropnav::tools
