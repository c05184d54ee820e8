#include "aerostack/pipeline/baseline_diff.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "aerostack/util/options.h"

namespace aerostack {

void BaselineDiffOptions::DescribeFields(OptionSet* set) {
  set->Add("frame_gap", &frame_gap, "frame gap k of the three-frame difference (frames)",
           Range{1, 50});
  set->Add("threshold", &threshold, "grey-level difference counted as change", Range{1, 255});
  set->Add("min_area_m2", &min_area_m2, "smallest blob kept (m^2)", Range{0, 1e4});
  set->Add("max_area_m2", &max_area_m2, "largest blob kept (m^2)", Range{0, 1e5});
  set->Add("closing_m", &closing_m, "closing kernel size (m)", Range{0, 20});
}

void BaselineDiffOptions::Check() const {
  CheckFields(*this);
  CheckOption(max_area_m2 >= min_area_m2, kSection, "max_area_m2", max_area_m2,
              "must be >= baseline_diff.min_area_m2");
}

BaselineDiffDetector::BaselineDiffDetector(const BaselineDiffOptions& options,
                                           double gsd_m_per_px)
    : options_(options), gsd_(gsd_m_per_px) {
  options_.Check();
  const int k = std::max(1, static_cast<int>(std::lround(options_.closing_m / gsd_)) | 1);
  kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k});
}

void BaselineDiffDetector::Reset() { history_.clear(); }

void BaselineDiffDetector::Process(const cv::Mat& gray, const Homography& H_curr_from_prev,
                                   bool registered, std::vector<Detection>* detections) {
  detections->clear();
  if (!registered) history_.clear();
  for (auto& past : history_) past.H_curr_from_past = H_curr_from_prev * past.H_curr_from_past;

  const size_t gap = static_cast<size_t>(options_.frame_gap);
  if (history_.size() >= 2 * gap) {
    const Past& a = history_[history_.size() - gap];
    const Past& b = history_[history_.size() - 2 * gap];
    cv::warpPerspective(a.image, warped_, cv::Mat(a.H_curr_from_past), gray.size(),
                        cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::absdiff(gray, warped_, diff_a_);
    cv::warpPerspective(b.image, warped_, cv::Mat(b.H_curr_from_past), gray.size(),
                        cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::absdiff(gray, warped_, diff_b_);
    cv::min(diff_a_, diff_b_, diff_a_);
    cv::threshold(diff_a_, mask_, options_.threshold, 255, cv::THRESH_BINARY);
    cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    cv::morphologyEx(mask_, mask_, cv::MORPH_CLOSE, kernel_);
    const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
    const double px_per_m2 = 1.0 / (gsd_ * gsd_);
    for (int i = 1; i < n; ++i) {
      const double area = stats_.at<int>(i, cv::CC_STAT_AREA);
      if (area < options_.min_area_m2 * px_per_m2 || area > options_.max_area_m2 * px_per_m2) {
        continue;
      }
      Detection d;
      d.box = {double(stats_.at<int>(i, cv::CC_STAT_LEFT)), double(stats_.at<int>(i, cv::CC_STAT_TOP)),
               double(stats_.at<int>(i, cv::CC_STAT_WIDTH)),
               double(stats_.at<int>(i, cv::CC_STAT_HEIGHT))};
      d.score = 1.0;
      d.method = "baseline-diff";
      d.source = "frame";
      detections->push_back(d);
    }
  }

  // Keep 2k past frames; recycle the oldest buffer.
  Past entry;
  if (history_.size() >= 2 * gap) {
    entry = std::move(history_.front());
    history_.pop_front();
  }
  gray.copyTo(entry.image);
  entry.H_curr_from_past = Homography::eye();
  history_.push_back(std::move(entry));
}

}  // namespace aerostack
