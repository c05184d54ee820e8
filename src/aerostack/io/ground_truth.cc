#include "aerostack/io/ground_truth.h"

#include "aerostack/io/text_fields.h"

#include <algorithm>
#include <cstdlib>

#include <fmt/core.h>

#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"

namespace aerostack {

std::string_view ToString(ObjectClass c) {
  switch (c) {
    case ObjectClass::kCar: return "car";
    case ObjectClass::kVan: return "van";
    case ObjectClass::kTruck: return "truck";
    case ObjectClass::kBus: return "bus";
    case ObjectClass::kMotorcycle: return "motorcycle";
    case ObjectClass::kBicycle: return "bicycle";
    case ObjectClass::kPedestrian: return "pedestrian";
    case ObjectClass::kUnknown: break;
  }
  return "unknown";
}

bool FromString(std::string_view s, ObjectClass* c) {
  for (int i = 0; i <= 7; ++i) {
    const auto k = static_cast<ObjectClass>(i);
    if (s == ToString(k) || s == std::to_string(i)) {
      *c = k;
      return true;
    }
  }
  return false;
}

bool IsVehicle(ObjectClass c) {
  return c == ObjectClass::kCar || c == ObjectClass::kVan || c == ObjectClass::kTruck ||
         c == ObjectClass::kBus;
}

std::vector<GtObject> GroundTruth::Frame(int frame) const {
  std::vector<GtObject> out;
  for (const auto& o : objects)
    if (o.frame == frame) out.push_back(o);
  return out;
}

std::map<int, std::vector<GtObject>> GroundTruth::ByFrame() const {
  std::map<int, std::vector<GtObject>> out;
  for (const auto& o : objects) out[o.frame].push_back(o);
  return out;
}

int GroundTruth::MaxFrame() const {
  int m = -1;
  for (const auto& o : objects) m = std::max(m, o.frame);
  return m;
}

GroundTruth ParseGroundTruth(std::string_view text, const std::string& name,
                             const GroundTruthReadOptions& options) {
  GroundTruth gt;
  ForEachDataLine(text, name, [&](const std::vector<std::string>& f, const std::string& where) {
    GtObject o;
    if (f.size() == 5) {
      o.frame = ParseInteger(f[0], where, "frame");
      o.id = 0;
      o.has_id = false;
      o.box = {ParseNumber(f[1], where, "x"), ParseNumber(f[2], where, "y"),
               ParseNumber(f[3], where, "w"), ParseNumber(f[4], where, "h")};
    } else if (f.size() >= 6) {
      o.frame = ParseInteger(f[0], where, "frame");
      o.id = ParseInteger(f[1], where, "id");
      o.box = {ParseNumber(f[2], where, "x"), ParseNumber(f[3], where, "y"),
               ParseNumber(f[4], where, "w"), ParseNumber(f[5], where, "h")};
      if (f.size() >= 7) o.consider = ParseNumber(f[6], where, "consider flag") != 0;
      if (f.size() >= 8) {
        ObjectClass c = ObjectClass::kUnknown;
        if (!FromString(f[7], &c)) {
          const double v = ParseNumber(f[7], where, "class");
          if (v < 0) throw Error(fmt::format("{}: class {} is negative", where, f[7]));
        }
        o.object_class = c;
      }
      if (f.size() >= 9) o.visibility = ParseNumber(f[8], where, "visibility");
    } else {
      throw Error(fmt::format(
          "{}: expected 'frame,x,y,w,h' or MOT 'frame,id,x,y,w,h,...', got {} fields", where,
          f.size()));
    }
    if (o.frame < 0 || (options.one_based && o.frame == 0)) {
      throw Error(fmt::format("{}: frame {} is below the first frame ({})", where, o.frame,
                              options.one_based ? 1 : 0));
    }
    if (options.one_based) o.frame -= 1;
    if (o.frame < 0) throw Error(fmt::format("{}: negative frame {}", where, o.frame));
    if (o.box.w < 0 || o.box.h < 0) {
      LogWarning("{}: negative box size {}x{} normalised", where, o.box.w, o.box.h);
      if (o.box.w < 0) {
        o.box.x += o.box.w;
        o.box.w = -o.box.w;
      }
      if (o.box.h < 0) {
        o.box.y += o.box.h;
        o.box.h = -o.box.h;
      }
    }
    if (options.dnc_classes.count(o.object_class) != 0) o.consider = false;
    if (const auto colon = where.rfind(':'); colon != std::string::npos) {
      o.line = std::atoi(where.c_str() + colon + 1);
    }
    gt.objects.push_back(o);
  });
  return gt;
}

GroundTruth ReadGroundTruth(const std::string& path, const GroundTruthReadOptions& options) {
  return ParseGroundTruth(ReadTextFile(path, "ground-truth file"), path, options);
}

std::string FormatMotGroundTruthLine(const GtObject& o) {
  return fmt::format("{},{},{:.2f},{:.2f},{:.2f},{:.2f},{},{},{:.3f}\n", o.frame, o.id, o.box.x,
                     o.box.y, o.box.w, o.box.h, o.consider ? 1 : 0,
                     static_cast<int>(o.object_class), o.visibility);
}

}  // namespace aerostack
