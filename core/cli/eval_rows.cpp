// `cropnav eval-rows --detector NAME --crbd DIR [--split all|dev|val] [--set KEY=VALUE]...
// [--out DIR]`: scores a detector on the Crop Row Benchmark Dataset (images/ and gt/*.crp
// under DIR). The scoring (tracked-row error, heading, all-rows matching, CRDA) and the
// development/validation split live in cropnav/tools/crbd.hpp; this file parses, runs and
// prints.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "command.hpp"
#include "cropnav/tools/crbd.hpp"
#include "cropnav/tools/detect_rows.hpp"
#include "cropnav/tools/files.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace cropnav::cli {
namespace {

using tools::CrbdGroundTruth;
using tools::CrbdImageScore;
using tools::CrbdSplit;
using tools::CrbdSummary;

struct ImageRecord {
  std::string name;
  int width = 0, height = 0;
  std::string status = "ok";  // ok, or what went wrong
  bool evaluated = false;
  int plants = 0;
  CrbdImageScore score;
};

void print_summary(std::ostream& out, const std::string& detector, const std::string& split,
                   const std::vector<ImageRecord>& records, double success_error) {
  std::vector<CrbdImageScore> scores, dev, val;
  for (const ImageRecord& r : records) {
    if (!r.evaluated) continue;
    scores.push_back(r.score);
    (tools::in_crbd_split(r.name, CrbdSplit::kDevelopment) ? dev : val).push_back(r.score);
  }
  const CrbdSummary s = tools::summarize_crbd(scores);
  out << std::fixed << std::setprecision(4);
  out << "detector: " << detector << "\n"
      << "split: " << split << "\n"
      << "images: " << records.size() << " (scored " << s.scored << ")\n"
      << "tracked-row success (error < " << success_error << "): " << s.successes << "/" << s.scored
      << " = " << s.success_pct << " %\n"
      << "tracked-row error (fraction of row spacing): mean " << s.mean_error << ", median "
      << s.median_error << "\n"
      << "heading error (deg): mean " << s.mean_heading_deg << ", median " << s.median_heading_deg
      << "\n"
      << "all rows: gt " << s.gt_rows << ", detected " << s.det_rows << ", matched " << s.matched
      << ", precision " << s.precision << ", recall " << s.recall << ", F1 " << s.f1 << "\n"
      << "CRDA (3 central rows, sigma 0.1 spacing): " << s.mean_crda << "\n";
  if (split == "all" && !dev.empty() && !val.empty()) {
    for (const auto& [label, part] : {std::pair{"dev", &dev}, std::pair{"val", &val}}) {
      const CrbdSummary p = tools::summarize_crbd(*part);
      out << "part " << label << ": success " << p.successes << "/" << p.scored << " = "
          << p.success_pct << " %, mean error " << p.mean_error << ", median error "
          << p.median_error << ", CRDA " << p.mean_crda << ", F1 " << p.f1 << "\n";
    }
  }
  std::string failing;
  for (const ImageRecord& r : records)
    if (r.evaluated && !r.score.success) failing += " " + r.name;
  out << "failed images:" << (failing.empty() ? " none" : failing) << "\n";
}

void write_csv(std::ostream& csv, const std::vector<ImageRecord>& records) {
  csv << "image,width,height,status,plants,gt_rows,det_rows,matched,tracked_error,"
         "heading_error_deg,success,crda\n";
  csv << std::fixed << std::setprecision(4);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const ImageRecord& r : records) {
    const CrbdImageScore& s = r.score;
    csv << r.name << "," << r.width << "," << r.height << "," << r.status << "," << r.plants << ","
        << s.gt_rows << "," << s.det_rows << "," << s.matched << ","
        << (r.evaluated ? s.tracked_error : nan) << "," << s.heading_error_deg << ","
        << (s.success ? 1 : 0) << "," << (r.evaluated ? s.crda : nan) << "\n";
  }
}

// Runs the detector on one image and scores it (an overlay into overlay_dir unless empty);
// problems counts what went wrong (each also reported on stderr).
ImageRecord score_image(Detector& detector, const fs::path& path, const fs::path& gt_dir,
                        const fs::path& overlay_dir, int& problems) {
  ImageRecord record;
  record.name = path.filename().string();
  cv::Mat image;
  std::string error;
  if (!tools::load_frame(path.string(), image, error)) {
    std::cerr << "cropnav eval-rows: error: image '" << path.string() << "': " << error << "\n";
    record.status = "unreadable image";
    ++problems;
    return record;
  }
  record.width = image.cols;
  record.height = image.rows;
  CrbdGroundTruth gt;
  const std::string gt_path = (gt_dir / (path.stem().string() + ".crp")).string();
  if (!tools::read_crp(gt_path, image.cols, image.rows, gt, error)) {
    std::cerr << "cropnav eval-rows: error: ground truth '" << gt_path << "': " << error
              << " (image " << record.name << " not scored)\n";
    record.status = "no ground truth";
    ++problems;
    return record;
  }
  Detections det;
  DetectOptions detect_options;
  detect_options.want_mask = !overlay_dir.empty();
  detector.detect(tools::view_of(image), detect_options, det);
  const tools::RowsResult rows = tools::rows_for(det, image.cols, image.rows);
  record.plants = static_cast<int>(det.plants.size());
  record.evaluated = true;
  record.score = tools::score_crbd_image(gt, rows);
  if (!overlay_dir.empty()) {
    try {
      tools::write_image_file(overlay_dir / (path.stem().string() + ".png"),
                              tools::draw_crbd_overlay(image, gt, record.score, det, rows));
    } catch (const tools::OutputError& e) {
      std::cerr << "cropnav eval-rows: error: " << e.what() << "\n";
      ++problems;
    }
  }
  return record;
}

int run_eval_rows(const std::vector<std::string>& args) {
  po::options_description options("options");
  std::string detector_name, library, crbd_dir, out_dir, split_text = "all";
  std::vector<std::string> sets;
  options.add_options()                                                                         //
      ("detector", po::value(&detector_name)->required(), "detector plugin name (exg, hough)")  //
      ("library", po::value(&library), "explicit plugin library path")                          //
      ("set", po::value(&sets)->composing(), "KEY=VALUE detector parameter (repeatable)")       //
      ("crbd", po::value(&crbd_dir)->required(), "CRBD folder with images/ and gt/")            //
      ("split", po::value(&split_text)->default_value("all"),
       "images to score: all, dev (floor(n/7) even) or val (odd)")  //
      ("out", po::value(&out_dir), "write eval_rows.csv, summary.txt and overlays/ here");
  po::positional_options_description positional;
  po::variables_map vm;
  int exit_code = kExitOk;
  const std::string usage =
      "cropnav eval-rows --detector NAME --crbd DIR [--split all|dev|val] [--set KEY=VALUE]... "
      "[--out DIR]";
  if (!parse_command_line(args, options, positional, usage, vm, exit_code)) return exit_code;

  return run_guarded("eval-rows", [&]() -> int {
    CrbdSplit split = CrbdSplit::kAll;
    if (!tools::parse_crbd_split(split_text, split))
      throw ConfigError("--split '" + split_text + "': expected all, dev or val");
    const fs::path image_dir = fs::path(crbd_dir) / "images", gt_dir = fs::path(crbd_dir) / "gt";
    std::error_code ec;
    if (!fs::is_directory(image_dir, ec))
      throw ConfigError("--crbd '" + crbd_dir + "': no images/ folder in it");
    const std::vector<std::string> images = tools::list_crbd_images(image_dir.string(), split);
    if (images.empty())
      throw ConfigError("--crbd '" + crbd_dir + "': images/ holds no images in split '" +
                        split_text + "'");

    const PluginHost host;
    std::shared_ptr<Detector> detector = tools::make_detector(host, detector_name, library, sets);
    fs::path overlay_dir;
    if (!out_dir.empty()) {
      overlay_dir = fs::path(out_dir) / "overlays";
      fs::create_directories(overlay_dir, ec);
      if (ec)
        throw std::runtime_error("cannot create '" + overlay_dir.string() + "': " + ec.message());
    }

    std::vector<ImageRecord> records;
    int problems = 0;
    for (const std::string& path : images)
      records.push_back(score_image(*detector, path, gt_dir, overlay_dir, problems));

    std::ostringstream summary;
    print_summary(summary, detector_name, split_text, records,
                  tools::CrbdScoreOptions{}.success_error);
    std::cout << summary.str();
    if (!out_dir.empty()) {
      std::ostringstream csv;
      write_csv(csv, records);
      // OutputError: exit 3, naming the file.
      tools::write_text_file(fs::path(out_dir) / "eval_rows.csv", csv.str());
      tools::write_text_file(fs::path(out_dir) / "summary.txt", summary.str());
    }
    return problems > 0 ? kExitRuntime : kExitOk;
  });
}

}  // namespace

CROPNAV_COMMAND("eval-rows", "score a detector on the Crop Row Benchmark Dataset", run_eval_rows);

}  // namespace cropnav::cli
