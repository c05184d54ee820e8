// `aerostack stats --gt GT [--fps F]`: Table-1-style statistics of a
// ground-truth file (evaluation/gt_statistics.h).
#include <fmt/core.h>

#include <cstdio>
#include <memory>
#include <string>

#include "aerostack/cli/command_registry.h"
#include "aerostack/evaluation/gt_statistics.h"
#include "aerostack/evaluation/report.h"
#include "aerostack/io/ground_truth.h"
#include "aerostack/util/atomic_file.h"
#include "aerostack/util/error.h"

namespace aerostack::cli {
namespace {

struct StatsState {
  std::string gt;
  double fps = 25.0;  // the paper's SEQ1-3 (Table 1); EgTest01 is 30 Hz
  bool one_based = false;
  std::string dnc_classes = "motorcycle,bicycle,pedestrian";
  std::string json;
};

int RunStats(const StatsState& s) {
  if (!(s.fps > 0 && s.fps <= 1000)) {
    throw Error(fmt::format("--fps {}: must be in (0, 1000] Hz", s.fps));
  }
  GroundTruthReadOptions read;
  read.one_based = s.one_based;
  read.dnc_classes = ParseClassList(s.dnc_classes, "--dnc-class");
  if (!s.json.empty()) CheckWritableOutputPath(s.json);
  const GroundTruthStatistics st = ComputeGroundTruthStatistics(ReadGroundTruth(s.gt, read), s.fps);
  std::fputs(FormatStatistics(s.gt, st).c_str(), stdout);
  if (!s.json.empty()) {
    nlohmann::json j = {{"gt", s.gt},
                        {"frames", st.frames},
                        {"first_frame", st.first_frame},
                        {"last_frame", st.last_frame},
                        {"annotated_frames", st.annotated_frames},
                        {"fps", st.fps},
                        {"moving_objects", st.objects},
                        {"single_detections", st.boxes},
                        {"moving_vehicles", st.vehicle_objects},
                        {"vehicle_single_detections", st.vehicle_boxes},
                        {"dnc_objects", st.dnc_objects},
                        {"dnc_single_detections", st.dnc_boxes}};
    WriteFileAtomically(s.json, j.dump(2) + "\n");
  }
  return 0;
}

CommandRun SetUp(CLI::App* sub) {
  auto s = std::make_shared<StatsState>();
  sub->add_option("--gt", s->gt, "ground-truth file (MOT gt or frame,x,y,w,h)")->required();
  sub->add_option("--fps", s->fps, "frame rate in Hz")->capture_default_str();
  sub->add_flag("--one-based", s->one_based, "frame numbers start at 1");
  sub->add_option("--dnc-class", s->dnc_classes,
                  "classes treated as do-not-care, comma-separated, or none")
      ->capture_default_str();
  sub->add_option("--json", s->json, "also write the statistics as JSON to this file");
  return [s] { return RunStats(*s); };
}

const CommandRegistrar kRegistrar{
    "stats", "Ground-truth statistics (Table 1: frames, objects, boxes, vehicles vs do-not-care)",
    SetUp};

}  // namespace
}  // namespace aerostack::cli
