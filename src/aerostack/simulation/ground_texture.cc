// The static ground texture: blocks (buildings, parking lots, plazas,
// parks) or meadow, roads with markings, and fine grain.
#include "aerostack/simulation/world_internal.h"

namespace aerostack::simulation {

using namespace world_internal;  // NOLINT(google-build-using-namespace)

void World::PaintGround(Rng* rng) {
  texture_.setTo(cv::Scalar(scene_.textured_blocks ? 100 : 110));
  // Blocks between roads (and the world border).
  std::vector<double> xs{-kSidewalkEdgeM}, ys{-kSidewalkEdgeM};
  for (const Road& r : roads_) (r.horizontal ? ys : xs).push_back(r.position);
  xs.push_back(size_m_ + kSidewalkEdgeM);
  ys.push_back(size_m_ + kSidewalkEdgeM);
  if (scene_.textured_blocks) {
    for (size_t i = 0; i + 1 < xs.size(); ++i)
      for (size_t j = 0; j + 1 < ys.size(); ++j)
        PaintBlock(cv::Rect2d(xs[i] + kSidewalkEdgeM, ys[j] + kSidewalkEdgeM,
                              xs[i + 1] - xs[i] - 2 * kSidewalkEdgeM,
                              ys[j + 1] - ys[j] - 2 * kSidewalkEdgeM),
                   rng);
  } else {
    PaintMeadow(rng);
  }
  PaintRoads(rng);

  // Low-frequency brightness variation and fine grain over everything.
  const int n = texture_.rows;
  const int coarse_n = std::max(2, n / 48);
  cv::Mat coarse(coarse_n, coarse_n, CV_8UC1), smooth;  // 128 + 7 x N(0, 1)
  for (int r = 0; r < coarse_n; ++r)
    for (int c = 0; c < coarse_n; ++c) coarse.at<uint8_t>(r, c) = Grey(128 + 7.0 * rng->Normal());
  cv::resize(coarse, smooth, texture_.size(), 0, 0, cv::INTER_CUBIC);
  uint64_t state = rng->Bits() | 1;
  const double grain = scene_.ground_noise;
  for (int r = 0; r < n; ++r) {
    uint8_t* row = texture_.ptr<uint8_t>(r);
    const uint8_t* low = smooth.ptr<uint8_t>(r);
    for (int c = 0; c < n; ++c) {
      state ^= state << 13;
      state ^= state >> 7;
      state ^= state << 17;
      const double u = static_cast<double>(state >> 40) * 0x1.0p-24 - 0.5;  // [-0.5, 0.5)
      row[c] = Grey(row[c] + (low[c] - 128) + 2.0 * grain * u);
    }
  }
}

void World::PaintMeadow(Rng* rng) {
  const int n = texture_.rows;
  // Two octaves of smooth noise: tufts (~1 m) and patches (~4 m).
  cv::Mat meadow(n, n, CV_32FC1, cv::Scalar(0));
  const double octaves[2][2] = {{1.0, 0.8}, {4.0, 0.6}};  // cell m, weight
  for (const auto& [cell_m, weight] : octaves) {
    const int cells = std::max(2, static_cast<int>(std::ceil(size_m_ / cell_m)));
    cv::Mat coarse(cells, cells, CV_32FC1), fine;
    for (int r = 0; r < cells; ++r)
      for (int c = 0; c < cells; ++c)
        coarse.at<float>(r, c) = static_cast<float>(weight * rng->Normal());
    cv::resize(coarse, fine, texture_.size(), 0, 0, cv::INTER_CUBIC);
    meadow += fine;
  }
  const double contrast = scene_.meadow_contrast;
  for (int r = 0; r < n; ++r) {
    uint8_t* row = texture_.ptr<uint8_t>(r);
    const float* m = meadow.ptr<float>(r);
    for (int c = 0; c < n; ++c) row[c] = Grey(row[c] + contrast * m[c]);
  }
  // Shrubs: dark round blobs with a lighter rim, strong isolated corners.
  const int shrubs = static_cast<int>(scene_.shrubs_per_100m2 * size_m_ * size_m_ / 100.0);
  for (int i = 0; i < shrubs; ++i) {
    const cv::Point2d centre(rng->Uniform(0, size_m_), rng->Uniform(0, size_m_));
    const double radius_px = rng->Uniform(0.4, 1.2) * px_per_m_;
    const cv::Point centre_px(static_cast<int>(centre.x * px_per_m_),
                              static_cast<int>(centre.y * px_per_m_));
    const double shade = rng->Uniform(-45, -20);
    cv::circle(texture_, centre_px, static_cast<int>(radius_px + 1.5),
               cv::Scalar(Grey(110 - 0.3 * shade)), cv::FILLED, cv::LINE_AA);
    cv::circle(texture_, centre_px, std::max(1, static_cast<int>(radius_px)),
               cv::Scalar(Grey(110 + shade)), cv::FILLED, cv::LINE_AA);
  }
}

void World::PaintBlock(const cv::Rect2d& block, Rng* rng) {
  if (block.width < 10 || block.height < 10) return;
  Painter paint{&texture_, px_per_m_};
  const double x0 = block.x, y0 = block.y, x1 = block.x + block.width;
  double y1 = block.y + block.height;
  const double kind = rng->Uniform();
  if (kind < 0.5) {  // buildings
    paint.Rect(x0, y0, x1, y1, 125);
    const int cols = 2 + rng->Int(2), rows = 2 + rng->Int(2);
    const double cw = block.width / cols, rh = block.height / rows;
    for (int i = 0; i < cols; ++i) {
      for (int j = 0; j < rows; ++j) {
        const double m1 = rng->Uniform(2, 6), m2 = rng->Uniform(2, 6);
        const double bx0 = x0 + i * cw + m1, by0 = y0 + j * rh + m2;
        const double bx1 = x0 + (i + 1) * cw - rng->Uniform(2, 6),
                     by1 = y0 + (j + 1) * rh - rng->Uniform(2, 6);
        if (bx1 - bx0 < 6 || by1 - by0 < 6) continue;
        const double height = rng->Uniform(6, 20) * scene_.building_height_scale;
        const cv::Point2d sh = kSunShadowPerM * height;
        paint.Rect(bx0 + sh.x, by0 + sh.y, bx1 + sh.x, by1 + sh.y, 45);
        const double style = rng->Uniform();
        double g = rng->Uniform(70, 200);
        if (style < 0.1) g = 238;
        if (style > 0.92) g = 28;
        paint.Rect(bx0 - 0.3, by0 - 0.3, bx1 + 0.3, by1 + 0.3, Grey(g < 60 ? 90 : 40));
        // Walls darker than the roof, from its grey (no random draw, so the
        // texture is the same with or without tall buildings).
        buildings_.push_back({cv::Rect2d(bx0 - 0.3, by0 - 0.3, bx1 - bx0 + 0.6, by1 - by0 + 0.6),
                              height, Grey(35 + 0.45 * g)});
        if (rng->Chance(0.55)) {  // gable roof, ridge along the long side
          if (bx1 - bx0 > by1 - by0) {
            const double ym = 0.5 * (by0 + by1);
            paint.Rect(bx0, by0, bx1, ym, Grey(g));
            paint.Rect(bx0, ym, bx1, by1, Grey(g * 0.78));
            paint.Rect(bx0, ym - 0.2, bx1, ym + 0.2, Grey(g + 25));
          } else {
            const double xm = 0.5 * (bx0 + bx1);
            paint.Rect(bx0, by0, xm, by1, Grey(g));
            paint.Rect(xm, by0, bx1, by1, Grey(g * 0.78));
            paint.Rect(xm - 0.2, by0, xm + 0.2, by1, Grey(g + 25));
          }
        } else {  // flat roof with a few rooftop units
          paint.Rect(bx0, by0, bx1, by1, Grey(g));
          const int units = rng->Int(4);
          for (int u = 0; u < units; ++u) {
            const double ux = rng->Uniform(bx0 + 1, bx1 - 3), uy = rng->Uniform(by0 + 1, by1 - 3);
            const double us = rng->Uniform(1.2, 2.5);
            paint.Rect(ux + 0.6, uy + 0.4, ux + us + 0.6, uy + us + 0.4, Grey(g * 0.5));
            paint.Rect(ux, uy, ux + us, uy + us, Grey(std::min(250.0, g + 40)));
          }
        }
      }
    }
  } else if (kind < 0.65) {  // parking lot on part of the block, the rest grass
    paint.Rect(x0, y0, x1, y1, 92);
    y1 = y0 + std::min(block.height, 31.0);
    paint.Rect(x0, y0, x1, y1, 82);
    for (double ry = y0 + 1; ry + 5 < y1; ry += 12.5) {
      for (double sx = x0 + 1; sx + 2.5 < x1; sx += 2.6) paint.Rect(sx, ry, sx + 0.15, ry + 5, 185);
      paint.Rect(x0 + 1, ry + 5, x1 - 1, ry + 5.15, 185);
    }
  } else if (kind < 0.8) {  // paved plaza
    paint.Paving(x0, y0, x1, y1, 135, 3, rng);
  } else {  // park: darker grass, paths, trees painted flat (nothing drives there)
    paint.Rect(x0, y0, x1, y1, 88);
    paint.Rect(x0, 0.5 * (y0 + y1) - 1.5, x1, 0.5 * (y0 + y1) + 1.5, 150);
    paint.Rect(0.5 * (x0 + x1) - 1.5, y0, 0.5 * (x0 + x1) + 1.5, y1, 150);
    const int trees = 6 + rng->Int(10);
    for (int t = 0; t < trees; ++t) {
      const cv::Point2d c(rng->Uniform(x0 + 4, x1 - 4), rng->Uniform(y0 + 4, y1 - 4));
      const double r = rng->Uniform(2, 5);
      paint.Poly(Circle(c + kSunShadowPerM * 8.0, r, 16), 50);
      paint.Poly(Circle(c, r, 16), Grey(rng->Uniform(45, 75)));
    }
  }
  if (kind >= 0.5 && kind < 0.65) {
    // Remember the lot for parked cars: encoded as a pseudo-road-free area.
    for (double ry = y0 + 1; ry + 5 < y1; ry += 12.5) {
      for (double sx = x0 + 1; sx + 2.5 < x1; sx += 2.6) {
        if (!rng->Chance(0.5)) continue;
        Vehicle v;
        v.parked = true;
        v.look = RandomLook(rng, false, false);
        v.look.length = std::min(v.look.length, 4.8);
        v.look.width = std::min(v.look.width, 2.0);
        v.heading = rng->Chance(0.5) ? cv::Point2d(0, 1) : cv::Point2d(0, -1);
        v.pos =
            cv::Point2d(sx + 1.3 + rng->Uniform(-0.15, 0.15), ry + 2.5 + rng->Uniform(-0.2, 0.2));
        v.id = static_cast<int>(vehicles_.size()) + 1;
        vehicles_.push_back(v);
      }
    }
  }
}

void World::PaintRoads(Rng* rng) {
  Painter paint{&texture_, px_per_m_};
  const double S = size_m_;
  auto band = [&](const Road& r, double a, double b, uint8_t grey) {  // offsets a < b
    if (r.horizontal)
      paint.Rect(0, r.position + a, S, r.position + b, grey);
    else
      paint.Rect(r.position + a, 0, r.position + b, S, grey);
  };
  for (const Road& r : roads_) {
    if (scene_.textured_blocks) {
      band(r, -kSidewalkEdgeM, kSidewalkEdgeM, 150);
      band(r, -kSidewalkEdgeM, -kSidewalkEdgeM + 0.3, 110);
      band(r, kSidewalkEdgeM - 0.3, kSidewalkEdgeM, 110);
    }
    band(r, -kParkingEdgeM, kParkingEdgeM, Grey(asphalt_ - 8));
    band(r, -kParkingEdgeM, -kParkingEdgeM + 0.25, 170);  // kerb
    band(r, kParkingEdgeM - 0.25, kParkingEdgeM, 170);
  }
  for (const Road& r : roads_) band(r, -kRoadHalfWidthM, kRoadHalfWidthM, asphalt_);
  if (scene_.cobblestone_roads) {
    for (const Road& r : roads_) {
      if (r.horizontal)
        paint.Paving(0, r.position - kRoadHalfWidthM, S, r.position + kRoadHalfWidthM, asphalt_, 3,
                     rng);
      else
        paint.Paving(r.position - kRoadHalfWidthM, 0, r.position + kRoadHalfWidthM, S, asphalt_, 3,
                     rng);
    }
  }
  if (!scene_.markings) return;
  const uint8_t white = 215;
  for (const Road& r : roads_) {
    std::vector<double> cross;
    for (const Road& c : roads_)
      if (c.horizontal != r.horizontal) cross.push_back(c.position);
    // Segment [p0, p1] along the road at lateral offsets [a, b].
    auto mark = [&](double p0, double p1, double a, double b, uint8_t grey) {
      if (r.horizontal)
        paint.Rect(p0, r.position + a, p1, r.position + b, grey);
      else
        paint.Rect(r.position + a, p0, r.position + b, p1, grey);
    };
    // Stretches between junctions (markings stop kStopLineM before each).
    std::vector<double> bounds{-kStopLineM};
    for (double c : cross) bounds.push_back(c);
    bounds.push_back(S + kStopLineM);
    std::sort(bounds.begin(), bounds.end());
    for (size_t i = 0; i + 1 < bounds.size(); ++i) {
      const double p0 = std::max(0.0, bounds[i] + kStopLineM);
      const double p1 = std::min(S, bounds[i + 1] - kStopLineM);
      if (p1 <= p0) continue;
      mark(p0, p1, -0.3, -0.15, white);  // double centre line
      mark(p0, p1, 0.15, 0.3, white);
      mark(p0, p1, -kRoadHalfWidthM, -kRoadHalfWidthM + 0.15, white);  // edge lines
      mark(p0, p1, kRoadHalfWidthM - 0.15, kRoadHalfWidthM, white);
      for (double p = p0; p < p1; p += 9.0) {  // lane dividers, 3 m dash / 6 m gap
        const double q = std::min(p1, p + 3.0);
        mark(p, q, -kLaneWidthM - 0.07, -kLaneWidthM + 0.08, white);
        mark(p, q, kLaneWidthM - 0.07, kLaneWidthM + 0.08, white);
      }
    }
    for (double c : cross) {
      for (double sgn : {-1.0, 1.0}) {
        // Zebra crossing: 0.5 m stripes across the road.
        for (double t = -kRoadHalfWidthM + 0.3; t + 0.5 < kRoadHalfWidthM; t += 1.0) {
          const double p0 = c + sgn * kZebraNearM, p1 = c + sgn * kZebraFarM;
          mark(std::min(p0, p1), std::max(p0, p1), t, t + 0.5, white);
        }
        // Stop line across the lanes that approach this junction from this side
        // (right-hand traffic: +axis lanes are on the positive-offset side).
        const double p = c + sgn * kStopLineM;
        const double a = sgn < 0 ? 0.3 : -kRoadHalfWidthM, b = sgn < 0 ? kRoadHalfWidthM : -0.3;
        mark(p - 0.2, p + 0.2, a, b, white);
        if (scene_.cobblestone_roads) {  // direction arrows on the texture preset
          for (double lane_c : {0.5, 1.5}) {
            const double off = (sgn < 0 ? 1 : -1) * lane_c * kLaneWidthM;
            const double p2 = c + sgn * (kStopLineM + 6);
            mark(std::min(p2, p2 + sgn * 4), std::max(p2, p2 + sgn * 4), off - 0.1, off + 0.1,
                 white);
            mark(p2 + sgn * 0.5 - 0.4, p2 + sgn * 0.5 + 0.4, off - 0.6, off + 0.6, white);
          }
        }
      }
    }
  }
}

}  // namespace aerostack::simulation
