// `galibr eval --truth TRUTH RESULT [--json]`: errors of a result file against the ground truth,
// per axis, as in the paper. `galibr eval --kitti RESULT` prints the result in KITTI
// calib_velo_to_cam.txt form instead (no truth needed).
#include "drivers/io/result_file.hpp"
#include "drivers/truth.hpp"
#include "tools/galibr/command.hpp"
#include "tools/galibr/lib/eval_report.hpp"

#include <iostream>
#include <memory>

namespace galibr::tools {
namespace {

struct EvalArgs {
  std::string result;
  std::string truth;
  bool json = false;
  bool kitti = false;
  int camera = -1;
};

int run_eval(const EvalArgs& a) {
  const CalibrationResult result = drivers::read_result_file(a.result);
  if (a.kitti) {
    std::cout << drivers::to_kitti_calib_velo_to_cam(result);
    if (a.truth.empty()) return 0;
  }
  if (a.truth.empty()) {
    std::cerr << "galibr eval: --truth is required (or --kitti to print the KITTI form)\n";
    return 1;
  }
  drivers::TruthOptions topt;
  topt.camera = a.camera;
  const drivers::Truth truth = drivers::load_truth(a.truth, topt);
  const EvalReport report = evaluate(result, truth.T_camera_lidar);
  if (a.json) {
    std::cout << format_json(report) << "\n";
  } else {
    std::cout << "result: " << a.result << "\ntruth:  " << truth.source << "\n\n" << format_table(report);
  }
  return 0;
}

const bool registered = register_command({"eval", "Compare a result file with the ground truth (per-axis errors)",
  [](CLI::App& app) {
    auto a = std::make_shared<EvalArgs>();
    app.add_option("result", a->result, "Result YAML written by galibr calibrate / galibrd")->required();
    app.add_option("--truth,-t", a->truth, "truth.yaml (simulator), KITTI raw or odometry folder, or calib.txt");
    app.add_flag("--json", a->json, "Print one JSON line (absolute errors, cm and deg)");
    app.add_flag("--kitti", a->kitti, "Print the result as KITTI calib_velo_to_cam.txt");
    app.add_option("--camera", a->camera, "KITTI rectified camera index of the truth (-1 = auto)");
    return [a] { return run_eval(*a); };
  }});

}  // namespace
}  // namespace galibr::tools
