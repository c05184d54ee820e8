#include "aerostack/evaluation/detection_files.h"

#include <fmt/core.h>

#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "aerostack/io/text_fields.h"
#include "aerostack/util/error.h"

namespace aerostack {
namespace {

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

double Number(const nlohmann::json& o, const char* key, const std::string& where) {
  const auto it = o.find(key);
  if (it == o.end() || !it->is_number() || !std::isfinite(it->get<double>())) {
    throw Error(fmt::format("{}: detection needs a finite number \"{}\"", where, key));
  }
  return it->get<double>();
}

std::vector<FrameDetections> ReadJsonLines(const std::string& path, bool one_based) {
  const std::string text = ReadTextFile(path, "detection file");
  std::map<int, std::vector<Detection>> by_frame;
  std::map<int, double> time_s;
  size_t start = 0;
  for (int line = 1; start < text.size(); ++line) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string content = Trim(std::string_view(text).substr(start, end - start));
    start = end + 1;
    if (content.empty()) continue;
    const std::string where = fmt::format("{}:{}", path, line);
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(content);
    } catch (const nlohmann::json::exception&) {
      throw Error(where + ": invalid JSON");
    }
    if (!j.is_object() || !j.contains("frame") || !j["frame"].is_number_integer() ||
        !j.contains("detections") || !j["detections"].is_array()) {
      throw Error(where + ": expected {\"frame\": N, \"detections\": [...]}");
    }
    int frame = j["frame"].get<int>() - (one_based ? 1 : 0);
    if (frame < 0) throw Error(fmt::format("{}: negative frame {}", where, frame));
    std::vector<Detection>& dets = by_frame[frame];
    if (j.contains("t_s")) {
      if (!j["t_s"].is_number() || !std::isfinite(j["t_s"].get<double>()) ||
          j["t_s"].get<double>() < 0) {
        throw Error(where + ": \"t_s\" must be a finite number >= 0");
      }
      time_s[frame] = j["t_s"].get<double>();
    }
    for (const auto& o : j["detections"]) {
      if (!o.is_object()) throw Error(where + ": each detection must be an object");
      Detection d;
      d.box = {Number(o, "x", where), Number(o, "y", where), Number(o, "w", where),
               Number(o, "h", where)};
      if (d.box.w < 0 || d.box.h < 0) throw Error(where + ": negative box size");
      if (o.contains("score") && o["score"].is_number()) d.score = o["score"].get<double>();
      if (o.contains("id") && o["id"].is_number_integer()) d.id = o["id"].get<int>();
      if (o.contains("stack_id") && o["stack_id"].is_number_integer()) {
        d.stack_id = o["stack_id"].get<int>();
      }
      if (o.contains("source") && o["source"].is_string())
        d.source = o["source"].get<std::string>();
      dets.push_back(d);
    }
  }
  std::vector<FrameDetections> out;
  for (auto& [f, dets] : by_frame) {
    const auto t = time_s.find(f);
    out.push_back({f, std::move(dets), t == time_s.end() ? -1.0 : t->second});
  }
  return out;
}

std::vector<FrameDetections> ReadCsv(const std::string& path, bool one_based) {
  std::map<int, std::vector<Detection>> by_frame;
  ForEachDataLine(
      ReadTextFile(path, "detection file"), path,
      [&](const std::vector<std::string>& f, const std::string& where) {
        if (f.size() != 5 && f.size() < 6) {
          throw Error(fmt::format(
              "{}: expected MOT 'frame,id,x,y,w,h[,conf,...]' or 'frame,x,y,w,h', got {} fields",
              where, f.size()));
        }
        const size_t b = f.size() == 5 ? 1 : 2;  // first box field
        int frame = static_cast<int>(ParseNumber(f[0], where, "frame")) - (one_based ? 1 : 0);
        if (frame < 0) throw Error(fmt::format("{}: negative frame {}", where, frame));
        Detection d;
        if (b == 2) d.id = static_cast<int>(ParseNumber(f[1], where, "id"));
        d.box = {ParseNumber(f[b], where, "x"), ParseNumber(f[b + 1], where, "y"),
                 ParseNumber(f[b + 2], where, "w"), ParseNumber(f[b + 3], where, "h")};
        if (d.box.w < 0 || d.box.h < 0) throw Error(where + ": negative box size");
        if (f.size() >= 7) d.score = ParseNumber(f[6], where, "confidence");
        by_frame[frame].push_back(d);
      });
  std::vector<FrameDetections> out;
  for (auto& [frame, dets] : by_frame) out.push_back({frame, std::move(dets)});
  return out;
}

}  // namespace

std::vector<FrameDetections> ReadDetectionsFile(const std::string& path, bool one_based_frames) {
  if (EndsWith(path, ".jsonl")) return ReadJsonLines(path, one_based_frames);
  return ReadCsv(path, one_based_frames);
}

}  // namespace aerostack
