// `galibr lines IMAGE -o out.png`: draws the ELSED line segments of an image (and, with --lsd,
// OpenCV's LSD segments side by side) and prints how many were found and how long it took.
#include "core/refine/elsed_detector.hpp"
#include "drivers/io/image_file.hpp"
#include "drivers/io/png_encoder.hpp"
#include "tools/galibr/command.hpp"

#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace {

struct LinesOptions {
  std::string image;
  std::string out;
  bool lsd = false;
  int repeat = 5;
};

void draw(cv::Mat& canvas, const std::vector<cv::Vec4f>& segs, const cv::Scalar& color) {
  for (const auto& s : segs)
    cv::line(canvas, cv::Point2f(s[0], s[1]), cv::Point2f(s[2], s[3]), color, 1, cv::LINE_AA);
}

int run(const LinesOptions& o) {
  cv::Mat gray = galibr::drivers::read_image_file(o.image);
  if (gray.channels() == 3) cv::cvtColor(gray, gray, cv::COLOR_BGR2GRAY);
  galibr::refine::ElsedDetector elsed({}, gray.cols, gray.rows);
  double best = 1e9;
  std::vector<cv::Vec4f> segs;
  for (int i = 0; i < std::max(1, o.repeat); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto& found = elsed.detect(gray);
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
    segs.clear();
    for (const auto& s : found) segs.emplace_back(s.x0, s.y0, s.x1, s.y1);
  }
  std::printf("ELSED: %zu segments, %.2f ms (best of %d)\n", segs.size(), best, o.repeat);
  cv::Mat canvas;
  cv::cvtColor(gray, canvas, cv::COLOR_GRAY2BGR);
  canvas *= 0.6;
  cv::Mat left = canvas.clone();
  draw(left, segs, cv::Scalar(0, 255, 0));
  cv::Mat out = left;
  if (o.lsd) {
    auto lsd = cv::createLineSegmentDetector();
    std::vector<cv::Vec4f> lsegs;
    double lbest = 1e9;
    for (int i = 0; i < std::max(1, o.repeat); ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      lsd->detect(gray, lsegs);
      const auto t1 = std::chrono::steady_clock::now();
      lbest = std::min(lbest, std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::printf("LSD:   %zu segments, %.2f ms (best of %d)\n", lsegs.size(), lbest, o.repeat);
    cv::Mat right = canvas.clone();
    draw(right, lsegs, cv::Scalar(0, 128, 255));
    cv::putText(left, "ELSED", {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.8, {0, 255, 0}, 2);
    cv::putText(right, "OpenCV LSD", {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.8, {0, 128, 255}, 2);
    cv::vconcat(left, right, out);
  }
  if (!o.out.empty()) galibr::drivers::write_png_file(o.out, out);
  return 0;
}

const bool registered = galibr::tools::register_command(
    {"lines", "detect ELSED line segments in an image and draw them", [](CLI::App& app) {
       auto o = std::make_shared<LinesOptions>();
       app.add_option("image", o->image, "input image")->required();
       app.add_option("-o,--out", o->out, "output PNG with the segments drawn");
       app.add_flag("--lsd", o->lsd, "also run OpenCV's LSD and draw it below");
       app.add_option("--repeat", o->repeat, "timing repetitions (best reported)");
       return [o] { return run(*o); };
     }});

}  // namespace
