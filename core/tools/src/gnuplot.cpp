#include "cropnav/tools/gnuplot.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "cropnav/tools/files.hpp"

namespace cropnav::tools {

bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

bool run_gnuplot(const std::string& script, std::string& error) {
  namespace fs = std::filesystem;
  if (!gnuplot_available()) {
    error = "gnuplot not found (install gnuplot-nox); plots skipped";
    return false;
  }
  // A unique script file: sweeps plot from several processes at once.
  std::string name = (fs::temp_directory_path() / "cropnav-plot-XXXXXX.gp").string();
  const int fd = ::mkstemps(name.data(), 3);
  if (fd < 0) {
    error = "cannot create a temporary gnuplot script in " + fs::temp_directory_path().string();
    return false;
  }
  ::close(fd);
  const fs::path file = name;
  try {
    write_text_file(file, script);
  } catch (const std::exception& e) {
    error = e.what();
    std::error_code ignored;
    fs::remove(file, ignored);
    return false;
  }
  const fs::path log = file.string() + ".log";
  const int status =
      std::system(("gnuplot '" + file.string() + "' >'" + log.string() + "' 2>&1").c_str());
  if (status != 0) {
    error = "gnuplot failed: " + read_text_file(log).value_or("").substr(0, 400);
  }
  std::error_code ignored;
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
