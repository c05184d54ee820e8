// The interface both detection methods implement (paper Sec. 3.3): the
// model-free segmentation and the ICF + Real AdaBoost vehicle detector. The
// pipeline hands each an upright SearchPatch (a motion ROI or a stacked
// image) and maps the returned boxes back to the image.
#pragma once

#include <string_view>
#include <vector>

#include "aerostack/detection/search_patch.h"

namespace aerostack {

class ObjectDetector {
 public:
  virtual ~ObjectDetector() = default;
  // Appends boxes in patch coordinates. Must be thread-safe (const, no
  // shared mutable state): the pipeline calls it for many patches at once.
  virtual void Detect(const SearchPatch& patch, std::vector<ScoredBox>* boxes) const = 0;
  // "segmentation" or "detector"; written into the output files.
  virtual std::string_view method_name() const = 0;
};

}  // namespace aerostack
