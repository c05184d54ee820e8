#include "aerostack/registration/homography_estimator.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace aerostack {

bool IsPlausibleHomography(const RegistrationOptions& options, const Homography& H_in,
                           cv::Size image_size, std::string* why) {
  auto fail = [why](std::string reason) {
    if (why != nullptr) *why = std::move(reason);
    return false;
  };
  for (int i = 0; i < 9; ++i) {
    if (!std::isfinite(H_in.val[i])) return fail("homography is not finite");
  }
  if (!(std::fabs(H_in(2, 2)) > 1e-12)) return fail("homography has h33 = 0");
  const Homography H = H_in * (1.0 / H_in(2, 2));
  const double perspective =
      std::fabs(H(2, 0)) * image_size.width + std::fabs(H(2, 1)) * image_size.height;
  if (perspective > options.max_perspective) {
    return fail(fmt::format("perspective {:.4f} > {}", perspective, options.max_perspective));
  }
  // Jacobian of the mapping at the image centre.
  const double x = 0.5 * image_size.width, y = 0.5 * image_size.height;
  const double w = H(2, 0) * x + H(2, 1) * y + 1.0;
  if (!(w > 1e-6)) return fail("image centre maps behind the camera");
  const double u = (H(0, 0) * x + H(0, 1) * y + H(0, 2)) / w;
  const double v = (H(1, 0) * x + H(1, 1) * y + H(1, 2)) / w;
  const double a = (H(0, 0) - u * H(2, 0)) / w, b = (H(0, 1) - u * H(2, 1)) / w;
  const double c = (H(1, 0) - v * H(2, 0)) / w, d = (H(1, 1) - v * H(2, 1)) / w;
  const double det = a * d - b * c;
  if (!(det > 0)) return fail("homography flips the image");
  // Singular values of [a b; c d] in closed form.
  const double e = 0.5 * (a + d), f = 0.5 * (a - d), g = 0.5 * (c + b), h = 0.5 * (c - b);
  const double q = std::hypot(e, h), r = std::hypot(f, g);
  const double s1 = q + r, s2 = q - r;
  if (!(s2 > 1e-9)) return fail("homography is degenerate");
  if (s1 > 1.0 + options.max_scale_change || s2 < 1.0 - options.max_scale_change) {
    return fail(fmt::format("scale change {:.4f}..{:.4f} outside 1 +- {}", s2, s1,
                            options.max_scale_change));
  }
  if (s1 / s2 - 1.0 > options.max_anisotropy) {
    return fail(fmt::format("anisotropy {:.4f} > {}", s1 / s2 - 1.0, options.max_anisotropy));
  }
  return true;
}

namespace {

// Gauss-Newton steps on the squared reprojection error of the
// correspondences within `threshold_px` of H (the set is fixed by H), in
// coordinates normalised to zero mean and unit mean distance, with h33 = 1.
// Returns H itself when the steps do not lower the error.
Homography RefineOnInliers(const Homography& H, const std::vector<cv::Point2f>& prev,
                           const std::vector<cv::Point2f>& curr, int n, double threshold_px) {
  const double thr2 = threshold_px * threshold_px;
  // The inliers' points, then normalised in place.
  std::vector<cv::Point2d> a, b;
  a.reserve(n);
  b.reserve(n);
  cv::Point2d cp(0, 0), cc(0, 0);
  for (int i = 0; i < n; ++i) {
    const cv::Point2d p = Apply(H, cv::Point2d(prev[i]));
    const double dx = p.x - curr[i].x, dy = p.y - curr[i].y;
    if (!(dx * dx + dy * dy <= thr2)) continue;
    a.emplace_back(prev[i]);
    b.emplace_back(curr[i]);
    cp += a.back();
    cc += b.back();
  }
  const size_t m = a.size();
  if (m < 8) return H;
  cp *= 1.0 / m;
  cc *= 1.0 / m;
  double dp = 0, dc = 0;
  for (size_t k = 0; k < m; ++k) {
    dp += cv::norm(a[k] - cp);
    dc += cv::norm(b[k] - cc);
  }
  if (!(dp > 0 && dc > 0)) return H;
  const double sp = std::sqrt(2.0) * m / dp, sc = std::sqrt(2.0) * m / dc;
  const cv::Matx33d Tp(sp, 0, -sp * cp.x, 0, sp, -sp * cp.y, 0, 0, 1);
  const cv::Matx33d Tc(sc, 0, -sc * cc.x, 0, sc, -sc * cc.y, 0, 0, 1);
  for (size_t k = 0; k < m; ++k) {
    a[k] = Apply(Tp, a[k]);
    b[k] = Apply(Tc, b[k]);
  }
  const auto cost = [&](const cv::Matx33d& G) {
    double e = 0;
    for (size_t k = 0; k < a.size(); ++k) {
      const cv::Point2d q = Apply(G, a[k]);
      e += (q.x - b[k].x) * (q.x - b[k].x) + (q.y - b[k].y) * (q.y - b[k].y);
    }
    return e;
  };
  cv::Matx33d G = Tc * H * Tp.inv();
  if (!(std::fabs(G(2, 2)) > 1e-12)) return H;
  G *= 1.0 / G(2, 2);
  const double start = cost(G);
  double best = start;
  for (int iteration = 0; iteration < 3; ++iteration) {
    cv::Matx<double, 8, 8> JtJ = cv::Matx<double, 8, 8>::zeros();
    cv::Matx<double, 8, 1> Jtr = cv::Matx<double, 8, 1>::zeros();
    for (size_t k = 0; k < a.size(); ++k) {
      const double x = a[k].x, y = a[k].y;
      const double w = 1.0 / (G(2, 0) * x + G(2, 1) * y + 1.0);
      const double u = (G(0, 0) * x + G(0, 1) * y + G(0, 2)) * w;
      const double v = (G(1, 0) * x + G(1, 1) * y + G(1, 2)) * w;
      const double ju[8] = {x * w, y * w, w, 0, 0, 0, -u * x * w, -u * y * w};
      const double jv[8] = {0, 0, 0, x * w, y * w, w, -v * x * w, -v * y * w};
      const double ru = u - b[k].x, rv = v - b[k].y;
      for (int r = 0; r < 8; ++r) {
        Jtr(r) += ju[r] * ru + jv[r] * rv;
        for (int c = r; c < 8; ++c) JtJ(r, c) += ju[r] * ju[c] + jv[r] * jv[c];
      }
    }
    for (int r = 0; r < 8; ++r) {
      for (int c = 0; c < r; ++c) JtJ(r, c) = JtJ(c, r);
    }
    cv::Matx<double, 8, 1> step;
    if (!cv::solve(JtJ, -Jtr, step, cv::DECOMP_CHOLESKY)) break;
    cv::Matx33d next = G;
    for (int i = 0; i < 8; ++i) next.val[i] += step(i);
    const double e = cost(next);
    if (!(e < best)) break;
    best = e;
    G = next;
  }
  if (!(best < start)) return H;
  cv::Matx33d out = Tc.inv() * G * Tp;
  return out * (1.0 / out(2, 2));
}

}  // namespace

HomographyEstimate EstimateHomography(const RegistrationOptions& options,
                                      const std::vector<cv::Point2f>& prev,
                                      const std::vector<cv::Point2f>& curr, cv::Size image_size,
                                      std::vector<uchar>* inlier_mask) {
  HomographyEstimate est;
  est.correspondences = static_cast<int>(std::min(prev.size(), curr.size()));
  if (inlier_mask != nullptr) inlier_mask->assign(est.correspondences, 0);
  if (est.correspondences < std::max(4, options.min_inliers)) {
    est.failure = fmt::format("too few correspondences ({} < {})", est.correspondences,
                              std::max(4, options.min_inliers));
    return est;
  }
  cv::Mat prev_mat(est.correspondences, 1, CV_32FC2, const_cast<cv::Point2f*>(prev.data()));
  cv::Mat curr_mat(est.correspondences, 1, CV_32FC2, const_cast<cv::Point2f*>(curr.data()));
  // Many correspondences: the robust fit (and OpenCV's refinement) runs on
  // an evenly spaced subset, and Gauss-Newton refines on all the inliers.
  const int fit_max = options.fit_max_correspondences;
  const bool subset = fit_max > 0 && est.correspondences > fit_max;
  std::vector<cv::Point2f> sub_prev, sub_curr;
  cv::Mat fit_prev = prev_mat, fit_curr = curr_mat;
  if (subset) {
    sub_prev.reserve(fit_max);
    sub_curr.reserve(fit_max);
    for (int k = 0; k < fit_max; ++k) {
      const int i = static_cast<int>(static_cast<long long>(k) * est.correspondences / fit_max);
      sub_prev.push_back(prev[i]);
      sub_curr.push_back(curr[i]);
    }
    fit_prev = cv::Mat(fit_max, 1, CV_32FC2, sub_prev.data());
    fit_curr = cv::Mat(fit_max, 1, CV_32FC2, sub_curr.data());
  }
  const int method = options.method == HomographyMethod::kMagsac ? cv::USAC_MAGSAC : cv::RANSAC;
  cv::theRNG().state = static_cast<uint64_t>(options.seed) * 2654435761u + 1u;
  cv::Mat H_mat;
  try {
    H_mat = cv::findHomography(fit_prev, fit_curr, method, options.ransac_threshold_px,
                               cv::noArray(), options.ransac_iterations, options.ransac_confidence);
  } catch (const cv::Exception&) {
    H_mat.release();
  }
  if (H_mat.empty() || H_mat.type() != CV_64F) {
    est.failure = "robust fit found no homography (degenerate configuration)";
    return est;
  }
  Homography H;
  for (int i = 0; i < 9; ++i) H.val[i] = H_mat.at<double>(i / 3, i % 3);
  if (subset) H = RefineOnInliers(H, prev, curr, est.correspondences, options.ransac_threshold_px);
  if (!IsPlausibleHomography(options, H, image_size, &est.failure)) {
    // An ill-conditioned perspective part: fall back to the affine model
    // (robust fit + refinement), which is what a near-nadir camera mostly
    // needs, and accept it if it is plausible.
    if (!options.affine_fallback) return est;
    cv::Mat A;
    cv::theRNG().state = static_cast<uint64_t>(options.seed) * 2654435761u + 1u;
    try {
      A = cv::estimateAffine2D(prev_mat, curr_mat, cv::noArray(), cv::RANSAC,
                               options.ransac_threshold_px, options.ransac_iterations,
                               options.ransac_confidence, 10);
    } catch (const cv::Exception&) {
      A.release();
    }
    if (A.empty() || A.type() != CV_64F) return est;
    const Homography affine(A.at<double>(0, 0), A.at<double>(0, 1), A.at<double>(0, 2),
                            A.at<double>(1, 0), A.at<double>(1, 1), A.at<double>(1, 2), 0, 0, 1);
    std::string why;
    if (!IsPlausibleHomography(options, affine, image_size, &why)) {
      est.failure += "; affine fallback: " + why;
      return est;
    }
    est.failure.clear();
    H = affine;
  }
  // Inliers of the final (refined) H, their residuals and spread.
  const double thr2 = options.ransac_threshold_px * options.ransac_threshold_px;
  std::vector<float> residuals;
  residuals.reserve(est.correspondences);
  float min_x = 1e30f, max_x = -1e30f, min_y = 1e30f, max_y = -1e30f;
  for (int i = 0; i < est.correspondences; ++i) {
    const double x = prev[i].x, y = prev[i].y;
    const double w = H(2, 0) * x + H(2, 1) * y + H(2, 2);
    if (!(std::fabs(w) > 1e-12)) continue;
    const double u = (H(0, 0) * x + H(0, 1) * y + H(0, 2)) / w - curr[i].x;
    const double v = (H(1, 0) * x + H(1, 1) * y + H(1, 2)) / w - curr[i].y;
    const double e2 = u * u + v * v;
    if (!(e2 <= thr2)) continue;
    residuals.push_back(static_cast<float>(std::sqrt(e2)));
    if (inlier_mask != nullptr) (*inlier_mask)[i] = 1;
    min_x = std::min(min_x, curr[i].x);
    max_x = std::max(max_x, curr[i].x);
    min_y = std::min(min_y, curr[i].y);
    max_y = std::max(max_y, curr[i].y);
  }
  est.inliers = static_cast<int>(residuals.size());
  auto reject = [&](std::string why) {
    est.failure = std::move(why);
    if (inlier_mask != nullptr) inlier_mask->assign(est.correspondences, 0);
    return est;
  };
  if (est.inliers < options.min_inliers) {
    return reject(fmt::format("too few inliers ({} < {})", est.inliers, options.min_inliers));
  }
  if (est.inliers < options.min_inlier_ratio * est.correspondences) {
    return reject(fmt::format("inlier ratio {:.3f} < {}",
                              static_cast<double>(est.inliers) / est.correspondences,
                              options.min_inlier_ratio));
  }
  if (max_x - min_x < options.min_inlier_spread * image_size.width ||
      max_y - min_y < options.min_inlier_spread * image_size.height) {
    return reject("inliers cover too small a part of the image (degenerate)");
  }
  const auto mid = residuals.begin() + residuals.size() / 2;
  std::nth_element(residuals.begin(), mid, residuals.end());
  est.median_residual_px = *mid;
  est.H_curr_from_prev = H;
  est.success = true;
  return est;
}

}  // namespace aerostack
