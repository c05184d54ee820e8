#include "aerostack/io/detections.h"

#include <cmath>
#include <map>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "aerostack/io/text_fields.h"
#include "aerostack/util/error.h"

namespace aerostack {
namespace {

class MotCsvWriter : public DetectionWriter {
 public:
  MotCsvWriter(const std::string& path, bool one_based) : file_(path), one_based_(one_based) {}
  void WriteFrame(int frame, const std::vector<Detection>& detections, double) override {
    std::string text;
    const int f = frame + (one_based_ ? 1 : 0);
    for (const auto& d : detections) {
      text += fmt::format("{},{},{:.2f},{:.2f},{:.2f},{:.2f},{:.4f},-1,-1,-1\n", f, d.id, d.box.x,
                          d.box.y, d.box.w, d.box.h, d.score);
    }
    file_.Write(text);
    file_.Flush();
  }
  void Commit() override { file_.Commit(); }

 private:
  AtomicOutputFile file_;
  bool one_based_;
};

class JsonLinesWriter : public DetectionWriter {
 public:
  explicit JsonLinesWriter(const std::string& path) : file_(path) {}
  void WriteFrame(int frame, const std::vector<Detection>& detections, double time_s) override {
    nlohmann::json j;
    j["frame"] = frame;
    if (time_s >= 0) j["t_s"] = std::round(time_s * 1e6) / 1e6;
    j["detections"] = nlohmann::json::array();
    for (const auto& d : detections) {
      nlohmann::json o = {{"x", d.box.x},         {"y", d.box.y},     {"w", d.box.w},
                          {"h", d.box.h},         {"score", d.score}, {"method", d.method},
                          {"source", d.source}};
      if (d.stack_id >= 0) o["stack_id"] = d.stack_id;
      if (d.id >= 0) o["id"] = d.id;
      if (d.has_motion) {
        o["vx_px"] = d.vx_px;
        o["vy_px"] = d.vy_px;
        o["speed_kmh"] = d.speed_kmh;
        o["heading_deg"] = d.heading_deg;
      }
      j["detections"].push_back(std::move(o));
    }
    file_.Write(j.dump() + "\n");
    file_.Flush();
  }
  void Commit() override { file_.Commit(); }

 private:
  AtomicOutputFile file_;
};

}  // namespace

std::unique_ptr<DetectionWriter> MakeMotCsvWriter(const std::string& path, bool one_based_frames) {
  return std::make_unique<MotCsvWriter>(path, one_based_frames);
}

std::unique_ptr<DetectionWriter> MakeJsonLinesWriter(const std::string& path) {
  return std::make_unique<JsonLinesWriter>(path);
}

std::vector<FrameDetections> ReadMotDetections(const std::string& path, bool one_based_frames) {
  std::map<int, std::vector<Detection>> by_frame;
  ForEachDataLine(ReadTextFile(path, "detection file"), path,
                  [&](const std::vector<std::string>& f, const std::string& where) {
                    if (f.size() < 6) {
                      throw Error(fmt::format(
                          "{}: expected MOT 'frame,id,x,y,w,h[,conf,...]', got {} fields", where,
                          f.size()));
                    }
                    Detection d;
                    int frame = ParseInteger(f[0], where, "frame");
                    if (one_based_frames && frame == 0) {
                      throw Error(fmt::format("{}: frame 0 in a 1-based file", where));
                    }
                    if (frame < 0) throw Error(fmt::format("{}: negative frame {}", where, frame));
                    if (one_based_frames) frame -= 1;
                    if (frame < 0) throw Error(fmt::format("{}: negative frame {}", where, frame));
                    d.id = ParseInteger(f[1], where, "id");
                    d.box = {ParseNumber(f[2], where, "x"), ParseNumber(f[3], where, "y"),
                             ParseNumber(f[4], where, "w"), ParseNumber(f[5], where, "h")};
                    if (d.box.w < 0 || d.box.h < 0) {
                      throw Error(fmt::format("{}: negative box size", where));
                    }
                    if (f.size() >= 7) d.score = ParseNumber(f[6], where, "confidence");
                    by_frame[frame].push_back(d);
                  });
  std::vector<FrameDetections> out;
  for (auto& [f, dets] : by_frame) out.push_back({f, std::move(dets)});
  return out;
}

}  // namespace aerostack
