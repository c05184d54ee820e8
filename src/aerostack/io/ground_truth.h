// Ground-truth boxes and their file formats.
//
// MOTChallenge gt: frame,id,x,y,w,h,consider,class,visibility[,...]
//   `consider` 0 marks a do-not-care (DNC) object; classes listed as DNC (by
//   id or name, see ObjectClass) are DNC as well.
// Simple form: frame,x,y,w,h (one object per line, id = line's object 0).
// Frames are 0-based unless `one_based` is set (then 1 is subtracted).
// Boxes with negative width/height are normalised with a warning; malformed
// lines throw aerostack::Error naming file:line.
#pragma once

#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "aerostack/geometry/box.h"

namespace aerostack {

// Object classes used by the simulator and the evaluation. Numbers are what
// the 8th column of a MOT gt file holds.
enum class ObjectClass {
  kUnknown = 0,
  kCar = 1,
  kVan = 2,
  kTruck = 3,
  kBus = 4,
  kMotorcycle = 5,
  kBicycle = 6,
  kPedestrian = 7,
};
std::string_view ToString(ObjectClass c);
bool FromString(std::string_view s, ObjectClass* c);
bool IsVehicle(ObjectClass c);  // car, van, truck, bus

struct GtObject {
  int frame = 0;
  int id = -1;
  Box box;
  bool consider = true;  // false: do-not-care
  ObjectClass object_class = ObjectClass::kCar;
  double visibility = 1.0;
  bool has_id = true;  // false for the simple form, which has no id column
  int line = 0;        // line in the file it was read from (1-based; 0 = not read)
};

struct GroundTruth {
  std::vector<GtObject> objects;  // in file order
  // Objects of one frame (empty vector if none).
  std::vector<GtObject> Frame(int frame) const;
  std::map<int, std::vector<GtObject>> ByFrame() const;
  int MaxFrame() const;  // -1 if empty
};

struct GroundTruthReadOptions {
  bool one_based = false;
  // Classes treated as do-not-care (in addition to consider = 0).
  std::set<ObjectClass> dnc_classes = {ObjectClass::kMotorcycle, ObjectClass::kBicycle,
                                       ObjectClass::kPedestrian};
};

// Reads either format (detected per line from the number of fields).
GroundTruth ReadGroundTruth(const std::string& path, const GroundTruthReadOptions& options = {});
GroundTruth ParseGroundTruth(std::string_view text, const std::string& name,
                             const GroundTruthReadOptions& options = {});

// Writes MOT gt lines (0-based frames), e.g. for the simulator.
std::string FormatMotGroundTruthLine(const GtObject& o);

}  // namespace aerostack
