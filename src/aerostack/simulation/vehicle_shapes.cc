// Vehicle classes, sizes and grey levels, and their outlines seen from above.
#include "aerostack/simulation/world_internal.h"

namespace aerostack::simulation {

using namespace world_internal;  // NOLINT(google-build-using-namespace)

namespace {

// Local box of a vehicle: along in [a0, a1] x L, across in [b0, b1] x W.
std::vector<cv::Point2d> LocalQuad(const Vehicle& v, double a0, double a1, double b0, double b1) {
  const cv::Point2d d = v.heading, n = RightOf(v.heading);
  const double L = v.look.length, W = v.look.width;
  return {v.pos + d * (a1 * L) + n * (b0 * W), v.pos + d * (a1 * L) + n * (b1 * W),
          v.pos + d * (a0 * L) + n * (b1 * W), v.pos + d * (a0 * L) + n * (b0 * W)};
}

}  // namespace

VehicleLook World::RandomLook(Rng* rng, bool allow_two_wheeler, bool allow_large) {
  VehicleLook look;
  if (allow_two_wheeler && rng->Chance(scene_.two_wheeler_fraction)) {
    look.two_wheeler = true;
    const bool moto = rng->Chance(0.5);
    look.object_class = moto ? ObjectClass::kMotorcycle : ObjectClass::kBicycle;
    look.length = moto ? 2.1 : 1.8;
    look.width = moto ? 0.8 : 0.6;
    look.body = Grey(rng->Uniform(20, 230));
    look.roof = Grey(rng->Chance(0.5) ? 35 : 200);  // rider
    look.glass = look.roof;
    return look;
  }
  const double u = rng->Uniform();
  if (u < 0.75 || !allow_large) {
    look.object_class = ObjectClass::kCar;
    look.length = rng->Uniform(4.2, 4.9);
    look.width = rng->Uniform(1.7, 1.9);
  } else if (u < 0.87) {
    look.object_class = ObjectClass::kVan;
    look.length = rng->Uniform(5.0, 6.0);
    look.width = rng->Uniform(1.9, 2.1);
  } else if (u < 0.94) {
    look.object_class = ObjectClass::kTruck;
    look.length = rng->Uniform(8.0, 12.0);
    look.width = 2.5;
  } else {
    look.object_class = ObjectClass::kBus;
    look.length = rng->Uniform(10.0, 12.0);
    look.width = 2.55;
  }
  const double tone = rng->Uniform();
  if (tone < 0.35) {  // bright
    look.body = Grey(rng->Uniform(175, 245));
    look.glass = Grey(rng->Uniform(25, 55));
  } else if (tone < 0.7) {  // dark
    look.body = Grey(rng->Uniform(15, 60));
    look.glass = Grey(rng->Uniform(60, 90));
  } else {  // road-coloured, low contrast
    look.body = Grey(asphalt_ + rng->Uniform(-12, 12));
    look.glass = Grey(rng->Uniform(35, 60));
  }
  look.roof = Grey(look.body + rng->Uniform(-15, 15));
  if (look.object_class == ObjectClass::kTruck) look.roof = Grey(rng->Uniform(140, 240));
  return look;
}

void World::BodyOutline(const Vehicle& v, std::vector<cv::Point2d>* outline) {
  const cv::Point2d d = v.heading, n = RightOf(v.heading);
  const double a = 0.5 * v.look.length, b = 0.5 * v.look.width;
  outline->clear();
  if (v.look.object_class == ObjectClass::kCar || v.look.object_class == ObjectClass::kVan) {
    const double ch = std::min(0.35, 0.3 * b);  // chamfered corners
    for (const cv::Point2d& q :
         {cv::Point2d(a, -b + ch), cv::Point2d(a, b - ch), cv::Point2d(a - ch, b),
          cv::Point2d(-a + ch, b), cv::Point2d(-a, b - ch), cv::Point2d(-a, -b + ch),
          cv::Point2d(-a + ch, -b), cv::Point2d(a - ch, -b)})
      outline->push_back(v.pos + d * q.x + n * q.y);
  } else {
    for (const cv::Point2d& q :
         {cv::Point2d(a, -b), cv::Point2d(a, b), cv::Point2d(-a, b), cv::Point2d(-a, -b)})
      outline->push_back(v.pos + d * q.x + n * q.y);
  }
}

void World::BodyDetails(const Vehicle& v, std::vector<Occluder::Detail>* details) {
  details->clear();
  const VehicleLook& k = v.look;
  auto add = [&](double a0, double a1, double b0, double b1, uint8_t grey) {
    details->push_back({LocalQuad(v, a0, a1, b0, b1), grey});
  };
  switch (k.object_class) {
    case ObjectClass::kCar:
      add(-0.26, 0.12, -0.42, 0.42, k.roof);
      add(0.12, 0.30, -0.40, 0.40, k.glass);
      add(-0.40, -0.26, -0.38, 0.38, k.glass);
      break;
    case ObjectClass::kVan:
      add(-0.48, 0.30, -0.45, 0.45, k.roof);
      add(0.30, 0.42, -0.42, 0.42, k.glass);
      break;
    case ObjectClass::kTruck:
      add(0.27, 0.30, -0.5, 0.5, 30);
      add(-0.49, 0.27, -0.48, 0.48, k.roof);
      add(0.43, 0.48, -0.42, 0.42, k.glass);
      break;
    case ObjectClass::kBus:
      add(-0.48, 0.48, -0.36, 0.36, k.roof);
      add(-0.45, 0.42, 0.38, 0.48, k.glass);
      add(-0.45, 0.42, -0.48, -0.38, k.glass);
      add(-0.12, 0.05, -0.22, 0.22, Grey(k.roof + 35));
      break;
    default:  // two-wheelers: the rider
      add(-0.22, 0.12, -0.45, 0.45, k.roof);
      break;
  }
}

double World::BodyHeight(const Vehicle& v) {
  switch (v.look.object_class) {
    case ObjectClass::kTruck:
    case ObjectClass::kBus:
      return 3.3;
    case ObjectClass::kVan:
      return 2.2;
    case ObjectClass::kCar:
      return 1.5;
    default:
      return 1.3;
  }
}

cv::Point2d World::SunShadowPerM() { return kSunShadowPerM; }

}  // namespace aerostack::simulation
