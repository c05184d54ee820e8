// Every option struct reachable from config files, --set and
// `aerostack config --defaults`: the input, the pipeline's stages and the
// evaluation.
#pragma once

#include <memory>
#include <vector>

#include "aerostack/evaluation/metrics.h"
#include "aerostack/io/frame_source.h"
#include "aerostack/pipeline/gsd_estimate.h"
#include "aerostack/pipeline/pipeline.h"
#include "aerostack/util/options.h"

namespace aerostack::cli {

class AllOptions {
 public:
  AllOptions();
  AllOptions(const AllOptions&) = delete;
  AllOptions& operator=(const AllOptions&) = delete;

  FrameSourceOptions input;
  PipelineConfig pipeline;
  EvaluationOptions evaluation;
  GsdEstimateOptions gsd_estimate;
  // pipeline.gsd_m_per_px was set by the user (--gsd, a config file, --set)
  // or by the input (a simulated scene); otherwise it is estimated.
  bool gsd_given = false;
  // Around applying configs and assignments: BeginGsdCapture() marks
  // pipeline.gsd_m_per_px "not set" (0, outside its range, so any
  // assignment replaces it); EndGsdCapture() sets gsd_given from it (false
  // when `estimate` asks for the estimate anyway) and puts the default back
  // when nothing gave a GSD.
  void BeginGsdCapture();
  void EndGsdCapture(bool estimate = false);

  // Option sets bound to the fields above (valid while *this lives).
  std::vector<OptionSet*> Sets();
  void Check() const;

 private:
  std::vector<std::unique_ptr<OptionSet>> sets_;
  double default_gsd_ = 0;
};

}  // namespace aerostack::cli
