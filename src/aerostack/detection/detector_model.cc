#include "aerostack/detection/detector_model.h"

#include <fmt/core.h>

#include <dlfcn.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "aerostack/util/atomic_file.h"
#include "aerostack/util/error.h"

namespace aerostack {

namespace {

std::string F(double v) { return fmt::format("{:.9g}", v); }

// Splits the text into lines and the lines into whitespace-separated tokens,
// reporting problems as "name: line N: ...".
class ModelReader {
 public:
  ModelReader(std::string_view text, const std::string& name) : name_(name) {
    size_t start = 0;
    while (start < text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string_view::npos) end = text.size();
      lines_.emplace_back(text.substr(start, end - start));
      start = end + 1;
    }
  }

  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(fmt::format("{}: line {}: {}", name_, line_, what));
  }
  [[noreturn]] void Truncated(const std::string& expected) const {
    throw Error(fmt::format("{}: truncated model file (ends before {})", name_, expected));
  }

  // Next line's tokens; the first must equal `key`.
  std::vector<std::string> Next(const std::string& key) {
    if (index_ >= lines_.size()) Truncated("\"" + key + "\"");
    line_ = static_cast<int>(index_) + 1;
    std::istringstream in(lines_[index_++]);
    std::vector<std::string> tokens;
    for (std::string t; in >> t;) tokens.push_back(t);
    if (tokens.empty() || tokens[0] != key) {
      Fail(fmt::format("expected \"{}\", found \"{}\"", key, lines_[index_ - 1].substr(0, 40)));
    }
    return tokens;
  }
  bool AtEnd() const { return index_ >= lines_.size(); }
  size_t remaining_nonempty() const {
    size_t count = 0;
    for (size_t i = index_; i < lines_.size(); ++i)
      if (lines_[i].find_first_not_of(" \t\r") != std::string::npos) ++count;
    return count;
  }

  double Number(const std::string& token, const std::string& what) const {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (end == token.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
      Fail(fmt::format("{}: \"{}\" is not a finite number", what, token));
    }
    return v;
  }
  int Integer(const std::string& token, const std::string& what, int lo, int hi) const {
    const double v = Number(token, what);
    if (v != std::floor(v) || v < lo || v > hi) {
      Fail(fmt::format("{} = {} must be an integer in [{}, {}]", what, token, lo, hi));
    }
    return static_cast<int>(v);
  }
  void Count(const std::vector<std::string>& tokens, size_t n) const {
    if (tokens.size() != n) {
      Fail(fmt::format("\"{}\" needs {} values, found {}", tokens[0], n - 1, tokens.size() - 1));
    }
  }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::vector<std::string> lines_;
  size_t index_ = 0;
  int line_ = 0;
};

}  // namespace

std::string FormatDetectorModel(const DetectorModel& m) {
  const ChannelOptions& c = m.channels;
  std::string out;
  out += fmt::format("{}\nversion {}\n", kDetectorModelMagic, kDetectorModelVersion);
  out += fmt::format("window {} {}\n", m.window_width, m.window_height);
  out += fmt::format("gsd_m_per_px {}\n", F(m.gsd_m_per_px));
  out += fmt::format("object_box {} {} {} {}\n", F(m.object_box.x), F(m.object_box.y),
                     F(m.object_box.w), F(m.object_box.h));
  out += fmt::format("threshold {}\n", F(m.threshold));
  out += fmt::format(
      "channels shrink {} orientation_bins {} pre_smooth_radius {} norm_radius {} "
      "norm_constant {} post_smooth_radius {}\n",
      c.shrink, c.orientation_bins, c.pre_smooth_radius, c.norm_radius, F(c.norm_constant),
      c.post_smooth_radius);
  out += fmt::format("feature_dim {}\n", m.feature_dim());
  const BoostedTrees& t = m.trees;
  out += fmt::format("trees {} depth {}\n", t.num_trees(), t.depth());
  const int nodes = t.nodes_per_tree(), leaves = 1 << t.depth();
  for (int i = 0; i < t.num_trees(); ++i) {
    std::string line = "t";
    for (int n = 0; n < nodes; ++n) {
      line += fmt::format(" {} {}", t.node_feature()[i * nodes + n],
                          F(t.node_threshold()[i * nodes + n]));
    }
    for (int l = 0; l < leaves; ++l) line += " " + F(t.leaf_value()[i * leaves + l]);
    out += line + "\n";
  }
  out += "end\n";
  return out;
}

DetectorModel ParseDetectorModel(std::string_view text, const std::string& name) {
  if (text.empty()) throw Error(name + ": empty model file");
  ModelReader r(text, name);
  DetectorModel m;
  {
    const std::string first(text.substr(0, text.find('\n')));
    if (first != kDetectorModelMagic) {
      throw Error(
          fmt::format("{}: not an aerostack detector model (first line \"{}\", expected "
                      "\"{}\")",
                      name, first.substr(0, 40), kDetectorModelMagic));
    }
    r.Next(kDetectorModelMagic);
  }
  auto tok = r.Next("version");
  r.Count(tok, 2);
  const int version = r.Integer(tok[1], "version", 0, 1 << 30);
  if (version != kDetectorModelVersion) {
    throw Error(fmt::format("{}: unsupported model version {} (this build reads version {})", name,
                            version, kDetectorModelVersion));
  }
  tok = r.Next("window");
  r.Count(tok, 3);
  m.window_width = r.Integer(tok[1], "window width", 1, 4096);
  m.window_height = r.Integer(tok[2], "window height", 1, 4096);
  tok = r.Next("gsd_m_per_px");
  r.Count(tok, 2);
  m.gsd_m_per_px = r.Number(tok[1], "gsd_m_per_px");
  if (m.gsd_m_per_px <= 0) r.Fail("gsd_m_per_px must be positive");
  tok = r.Next("object_box");
  r.Count(tok, 5);
  m.object_box = {r.Number(tok[1], "object_box x"), r.Number(tok[2], "object_box y"),
                  r.Number(tok[3], "object_box w"), r.Number(tok[4], "object_box h")};
  if (m.object_box.w <= 0 || m.object_box.h <= 0) r.Fail("object_box must have a positive size");
  tok = r.Next("threshold");
  r.Count(tok, 2);
  m.threshold = r.Number(tok[1], "threshold");

  tok = r.Next("channels");
  r.Count(tok, 13);
  const char* keys[] = {"shrink",      "orientation_bins", "pre_smooth_radius",
                        "norm_radius", "norm_constant",    "post_smooth_radius"};
  for (int k = 0; k < 6; ++k) {
    if (tok[1 + 2 * k] != keys[k]) {
      r.Fail(fmt::format("channels: expected key \"{}\", found \"{}\"", keys[k], tok[1 + 2 * k]));
    }
  }
  ChannelOptions& c = m.channels;
  c.shrink = r.Integer(tok[2], "channels shrink", 1, 8);
  c.orientation_bins = r.Integer(tok[4], "channels orientation_bins", 1, 16);
  c.pre_smooth_radius = r.Integer(tok[6], "channels pre_smooth_radius", 0, 8);
  c.norm_radius = r.Integer(tok[8], "channels norm_radius", 0, 32);
  c.norm_constant = r.Number(tok[10], "channels norm_constant");
  c.post_smooth_radius = r.Integer(tok[12], "channels post_smooth_radius", 0, 4);
  try {
    c.Check();
  } catch (const Error& e) {
    r.Fail(e.what());
  }
  if (m.window_width % c.shrink != 0 || m.window_height % c.shrink != 0) {
    r.Fail(fmt::format("window {}x{} is not a multiple of shrink {}", m.window_width,
                       m.window_height, c.shrink));
  }

  tok = r.Next("feature_dim");
  r.Count(tok, 2);
  const int feature_dim = r.Integer(tok[1], "feature_dim", 1, 1 << 24);
  if (feature_dim != m.feature_dim()) {
    throw Error(fmt::format(
        "{}: feature_dim {} does not match the channel configuration ({} channels x {}x{} "
        "cells = {})",
        name, feature_dim, c.num_channels(), m.window_width / c.shrink, m.window_height / c.shrink,
        m.feature_dim()));
  }

  tok = r.Next("trees");
  r.Count(tok, 4);
  const int num_trees = r.Integer(tok[1], "trees", 0, 1 << 20);
  if (tok[2] != "depth") r.Fail("expected \"trees N depth D\"");
  const int depth = r.Integer(tok[3], "depth", 1, 6);
  m.trees = BoostedTrees(depth, feature_dim);
  const int nodes = (1 << depth) - 1, leaves = 1 << depth;
  std::vector<int32_t> features(nodes);
  std::vector<float> thresholds(nodes), leaf(leaves);
  for (int i = 0; i < num_trees; ++i) {
    if (r.AtEnd()) {
      throw Error(fmt::format("{}: truncated model file (expected {} trees, found {})", name,
                              num_trees, i));
    }
    tok = r.Next("t");
    if (tok.size() != static_cast<size_t>(1 + 2 * nodes + leaves)) {
      r.Fail(fmt::format("tree {} has {} values, expected {} (truncated or wrong depth)", i,
                         tok.size() - 1, 2 * nodes + leaves));
    }
    for (int n = 0; n < nodes; ++n) {
      const double f = r.Number(tok[1 + 2 * n], "feature index");
      if (f != std::floor(f) || f < 0 || f >= feature_dim) {
        r.Fail(fmt::format("tree {}: feature index {} outside [0, {}) (wrong feature dimension)", i,
                           tok[1 + 2 * n], feature_dim));
      }
      features[n] = static_cast<int32_t>(f);
      thresholds[n] = static_cast<float>(r.Number(tok[2 + 2 * n], "threshold"));
    }
    for (int l = 0; l < leaves; ++l) {
      leaf[l] = static_cast<float>(r.Number(tok[1 + 2 * nodes + l], "leaf value"));
    }
    m.trees.AddTree(features.data(), thresholds.data(), leaf.data());
  }
  if (r.AtEnd()) {
    throw Error(
        fmt::format("{}: truncated model file (no \"end\" after {} trees)", name, num_trees));
  }
  r.Next("end");
  if (r.remaining_nonempty() != 0) r.Fail("unexpected text after \"end\"");
  return m;
}

void SaveDetectorModel(const DetectorModel& model, const std::string& path) {
  WriteFileAtomically(path, FormatDetectorModel(model));
}

DetectorModel LoadDetectorModel(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open detector model for reading");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseDetectorModel(text.str(), path);
}

std::string DefaultDetectorModelPath() {
  namespace fs = std::filesystem;
  const char* file = "vehicle_detector.model";
  if (const char* dir = std::getenv(kDataDirEnv); dir != nullptr && *dir != '\0') {
    const fs::path path = fs::path(dir) / file;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      throw Error(fmt::format("{}: detector model not found (from {}={})", path.string(),
                              kDataDirEnv, dir));
    }
    return path.string();
  }
  // The binary that holds this code: the executable, or a shared object such
  // as the Python extension; then the executable itself.
  std::vector<fs::path> binaries;
  std::error_code ec;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&DefaultDetectorModelPath), &info) != 0 &&
      info.dli_fname != nullptr && *info.dli_fname != '\0') {
    const fs::path p = fs::weakly_canonical(fs::absolute(info.dli_fname, ec), ec);
    if (!ec) binaries.push_back(p);
  }
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) binaries.push_back(exe);
  std::vector<std::string> looked;
  for (const fs::path& binary : binaries) {
    const fs::path start = binary.parent_path();
    if (std::find(looked.begin(), looked.end(), start.string()) != looked.end()) continue;
    looked.push_back(start.string());
    fs::path dir = start;
    for (int up = 0; up <= kDataDirSearchDepth; ++up) {
      const fs::path candidate = dir / "share" / "aerostack" / file;
      if (fs::is_regular_file(candidate, ec)) return candidate.string();
      if (dir == dir.parent_path()) break;
      dir = dir.parent_path();
    }
  }
  std::string where;
  for (const auto& l : looked) where += (where.empty() ? "" : ", ") + l;
  std::string installed_dir;
#ifdef AEROSTACK_INSTALL_DATADIR
  // Programs built against an installed tree live elsewhere: the prefix the
  // build was configured to install into.
  const fs::path installed = fs::path(AEROSTACK_INSTALL_DATADIR) / file;
  if (fs::is_regular_file(installed, ec)) return installed.string();
  installed_dir = fs::path(AEROSTACK_INSTALL_DATADIR).string();
#endif
  throw Error(fmt::format(
      "detector model {} not found in share/aerostack/ beside or up to {} folders above {}{} "
      "(set {} to the folder that holds it, or detector.model_path)",
      file, kDataDirSearchDepth, where.empty() ? "the binary" : where,
      installed_dir.empty() ? "" : ", nor in " + installed_dir, kDataDirEnv));
}

}  // namespace aerostack
