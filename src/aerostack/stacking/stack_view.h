// Drawing of a master's stack (the paper's Figs. 1 and 5) for debug output.
#pragma once

#include <opencv2/core/mat.hpp>

#include "aerostack/motion/motion_types.h"

namespace aerostack {

class StackManager;

// The paper's Fig. 1/5 view of one master: the upright original stack area of
// `gray` (left) beside the stacked image (right), each magnified by `zoom`,
// with the master (cross) and its related vectors (dots) in the master's
// colour. Returns false (and leaves *view_bgr untouched) for an unknown master
// or an empty stack.
bool RenderStackView(const cv::Mat& gray, const MotionFrame& motion, int master_id, int zoom,
                     StackManager* manager, cv::Mat* view_bgr);

// A distinct colour per master id (BGR).
cv::Scalar MasterColor(int id);

}  // namespace aerostack
