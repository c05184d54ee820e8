#include "aerostack/cli/pipeline_flags.h"

#include <cstdio>

#include "aerostack/io/config.h"
#include "aerostack/util/error.h"

namespace aerostack::cli {

void AddPipelineFlags(CLI::App* app, PipelineFlags* f) {
  app->add_option("--config", f->config_path, "TOML config file (see `aerostack config --defaults`)");
  app->add_option("--set", f->assignments, "override one option: section.key=value (repeatable)");
  app->add_option("--method", f->method, "segmentation | detector | baseline-diff");
  app->add_option("--stacking", f->stacking, "off | accumulation | mean | median");
  app->add_option("--init", f->init, "stack initialisation: detections | kmeans");
  app->add_option("--stack-size", f->stack_size, "stack area WIDTHxLENGTH in px (e.g. 100x300)");
  app->add_option("--hmin", f->h_min, "minimum stack height H_min before a stack replaces a ROI");
  app->add_option("--height", f->height, "circular buffer size H (stack height)");
  app->add_option("--gsd", f->gsd,
                  "ground sampling distance of the input, m/px, or auto (estimated from the "
                  "moving vehicles in the first seconds; the default when neither this nor the "
                  "input gives one)");
  app->add_option("--fps", f->fps, "frame rate of the input, Hz");
  app->add_option("--threads", f->threads, "worker threads (0 = all cores)");
  app->add_option("--tracker", f->tracker,
                  "track ids: aerostack (default) | sort (the SORT baseline) | off");
}

void ApplyPipelineFlags(const PipelineFlags& f, AllOptions* o) {
  const auto sets = o->Sets();
  o->BeginGsdCapture();
  if (!f.config_path.empty()) ApplyConfigFile(f.config_path, sets);
  for (const auto& a : f.assignments) ApplyAssignment(a, sets);
  const auto set = [&](const char* key, const std::string& value) {
    ApplyAssignment(std::string(key) + "=" + value, sets);
  };
  if (!f.method.empty()) set("pipeline.method", f.method);
  if (!f.stacking.empty()) set("pipeline.stacking", f.stacking);
  if (!f.init.empty()) set("stacking.init", f.init);
  if (!f.stack_size.empty()) {
    double w = 0, l = 0;
    char x = 0;
    if (std::sscanf(f.stack_size.c_str(), "%lf%c%lf", &w, &x, &l) != 3 || (x != 'x' && x != 'X')) {
      throw Error("--stack-size \"" + f.stack_size + "\": expected WIDTHxLENGTH, e.g. 100x300");
    }
    set("stacking.area_width_px", std::to_string(w));
    set("stacking.area_length_px", std::to_string(l));
  }
  if (f.h_min) set("stacking.h_min", std::to_string(*f.h_min));
  if (f.height) set("stacking.height", std::to_string(*f.height));
  if (f.gsd && *f.gsd != "auto") set("pipeline.gsd_m_per_px", *f.gsd);
  o->EndGsdCapture(f.gsd && *f.gsd == "auto");
  if (f.fps) {
    set("pipeline.fps", std::to_string(*f.fps));
    set("input.fps", std::to_string(*f.fps));
  }
  if (f.threads) set("pipeline.threads", std::to_string(*f.threads));
  if (!f.tracker.empty()) set("tracking.tracker", f.tracker);
  o->Check();
}

}  // namespace aerostack::cli
