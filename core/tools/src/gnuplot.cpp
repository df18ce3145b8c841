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

namespace {

/// Why the picture gnuplot wrote at `path` is not a whole one; "" when it is.
std::string incomplete_picture(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) return "gnuplot exited with 0 but wrote no file";
  if (size == 0) return "gnuplot wrote an empty file";
  if (path.extension() == ".png") {
    // A PNG ends with the 12-byte IEND chunk; a cut-off file does not.
    static const std::string kIend("\0\0\0\0IEND\xae\x42\x60\x82", 12);
    const std::string bytes = read_text_file(path).value_or("");
    if (bytes.size() < 8 + kIend.size() || bytes.compare(0, 4, "\x89PNG") != 0 ||
        bytes.compare(bytes.size() - kIend.size(), kIend.size(), kIend) != 0)
      return "gnuplot's PNG is cut off (" + std::to_string(size) + " bytes, no IEND chunk)";
  }
  return "";
}

}  // namespace

PlotResult plot_to_file(const std::filesystem::path& output,
                        const std::function<std::string(const std::filesystem::path&)>& script_for,
                        std::string& error) {
  namespace fs = std::filesystem;
  if (!gnuplot_available()) {
    error = "gnuplot not found (install gnuplot-nox); plots skipped";
    return PlotResult::kNoGnuplot;
  }
  const fs::path temporary = temporary_name_for(output);
  std::error_code ignored;
  std::string why;
  if (!run_gnuplot(script_for(temporary), why)) {
    fs::remove(temporary, ignored);
    error = output.filename().string() + ": " + (why.empty() ? "gnuplot failed" : why);
    return PlotResult::kNotDrawn;
  }
  why = incomplete_picture(temporary);
  if (why.empty()) {
    try {
      commit_file(temporary, output);
      return PlotResult::kWritten;
    } catch (const std::exception& e) {
      error = e.what();
      return PlotResult::kFailed;
    }
  }
  fs::remove(temporary, ignored);
  fs::remove(output, ignored);  // an old picture must not pass for this one
  error = "cannot write '" + output.string() + "': " + why;
  return PlotResult::kFailed;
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
