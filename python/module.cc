// aerostack._core: the Python bindings (pybind11) behind the package
// `aerostack` (python/aerostack/__init__.py adds the generator detect() and
// re-exports the rest). Options are parsed by the same code as the command's
// (cli/option_sets.h, cli/pipeline_flags.h), so a keyword, a config file or
// a config dict is accepted or rejected exactly as `aerostack detect` would,
// with the same one-line message.
//
// Frames: numpy arrays, uint8 or uint16, H x W grey or H x W x 3 BGR (x 4
// BGRA) as OpenCV gives them. A uint8 grey array whose rows are contiguous is
// used in place (no copy; the pipeline keeps no reference to it after
// process() returns); anything else is converted to 8-bit grey the way the
// command's frame sources do (io/frame_source.h: ToGray8). The GIL is
// released while a frame is converted and processed.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/core.h>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>

#include <cctype>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "aerostack/cli/input_parameters.h"
#include "aerostack/cli/option_sets.h"
#include "aerostack/cli/pipeline_flags.h"
#include "aerostack/cli/run_report.h"
#include "aerostack/evaluation/detection_files.h"
#include "aerostack/evaluation/report.h"
#include "aerostack/evaluation/sequence_evaluation.h"
#include "aerostack/io/config.h"
#include "aerostack/io/detections.h"
#include "aerostack/io/frame_source.h"
#include "aerostack/io/ground_truth.h"
#include "aerostack/io/text_fields.h"
#include "aerostack/pipeline/frame_tracker.h"
#include "aerostack/pipeline/pipeline.h"
#include "aerostack/pipeline/read_ahead.h"
#include "aerostack/pipeline/stage_overlap.h"
#include "aerostack/simulation/sequence_writer.h"
#include "aerostack/simulation/simulator.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace py = pybind11;

namespace aerostack::python {
namespace {

// A message about a file the system could not open, read or write raises
// OSError; every other bad input ValueError.
bool IsFileError(std::string message) {
  for (char& c : message) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* s : {"cannot open", "cannot read", "cannot write", "cannot create",
                        "cannot rename", "cannot replace", "cannot remove", "cannot list",
                        "no such file", "permission denied", "not found", "is a directory"}) {
    if (message.find(s) != std::string::npos) return true;
  }
  return false;
}

std::string TypeName(const py::handle& h) {
  return py::str(py::type::of(h).attr("__name__")).cast<std::string>();
}

// A Python value as the text --set takes: True -> "true", 0.3 -> "0.3".
std::string ValueText(const py::handle& v, const std::string& key) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::hasattr(v, "__fspath__")) {
    return py::module_::import("os").attr("fspath")(v).cast<std::string>();
  }
  throw py::type_error(key + ": expected bool, int, float or str, got " + TypeName(v));
}

std::string PathText(const py::handle& v, const char* what) {
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::hasattr(v, "__fspath__")) {
    return py::module_::import("os").attr("fspath")(v).cast<std::string>();
  }
  throw py::type_error(std::string(what) + ": expected a path (str or os.PathLike), got " +
                       TypeName(v));
}

// Keyword options shared by Pipeline and detect(): the command's named flags
// (method="detector", stacking="median", gsd=0.3, ...), and "section.key"
// names (through **{...}) as --set assignments.
struct ParsedOptions {
  cli::PipelineFlags flags;
  std::vector<std::string> dict_assignments;  // from the config dict
  std::string config_path;
};

void ParseConfig(const py::object& config, ParsedOptions* out) {
  if (config.is_none()) return;
  if (py::isinstance<py::dict>(config)) {
    for (const auto& [section, table] : config.cast<py::dict>()) {
      const std::string name = py::str(section).cast<std::string>();
      if (!py::isinstance<py::dict>(table)) {
        throw Error("config[\"" + name + "\"]: expected a dict of keys, got " +
                    TypeName(table));
      }
      for (const auto& [key, value] : table.cast<py::dict>()) {
        const std::string full = name + "." + py::str(key).cast<std::string>();
        out->dict_assignments.push_back(full + "=" + ValueText(value, full));
      }
    }
    return;
  }
  out->config_path = PathText(config, "config");
}

void ParseKeywords(const py::dict& kwargs, ParsedOptions* out) {
  cli::PipelineFlags& f = out->flags;
  for (const auto& [k, v] : kwargs) {
    const std::string key = py::str(k).cast<std::string>();
    if (key.find('.') != std::string::npos) {
      f.assignments.push_back(key + "=" + ValueText(v, key));
      continue;
    }
    const auto text = [&] { return ValueText(v, key); };
    const auto number = [&] {
      if (py::isinstance<py::bool_>(v) ||
          !(py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v))) {
        throw py::type_error(key + ": expected a number, got " + TypeName(v));
      }
      return v.cast<double>();
    };
    const auto integer = [&] {
      if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v)) {
        throw py::type_error(key + ": expected an int, got " + TypeName(v));
      }
      return v.cast<int>();
    };
    if (key == "method") {
      f.method = text();
    } else if (key == "stacking") {
      f.stacking = text();
    } else if (key == "init") {
      f.init = text();
    } else if (key == "tracker") {
      f.tracker = text();
    } else if (key == "stack_size") {
      if (py::isinstance<py::tuple>(v) || py::isinstance<py::list>(v)) {
        const auto seq = v.cast<py::sequence>();
        if (seq.size() != 2) throw Error("stack_size: expected (width, length)");
        f.stack_size = ValueText(seq[0], key) + "x" + ValueText(seq[1], key);
      } else {
        f.stack_size = text();
      }
    } else if (key == "h_min" || key == "hmin") {
      f.h_min = integer();
    } else if (key == "height") {
      f.height = integer();
    } else if (key == "threads") {
      f.threads = integer();
    } else if (key == "gsd") {
      f.gsd = py::isinstance<py::str>(v) ? text() : fmt::format("{}", number());
    } else if (key == "fps") {
      f.fps = number();
    } else {
      throw py::type_error(
          "unexpected keyword argument '" + key +
          "' (expected method, stacking, init, tracker, stack_size, h_min, height, gsd, fps, "
          "threads, or "
          "\"section.key\" through **{...})");
    }
  }
}

// Applies defaults < config (file or dict) < "section.key" keywords < named
// keywords, as the command does, and validates the result.
void ApplyOptions(const ParsedOptions& p, cli::AllOptions* options) {
  cli::PipelineFlags flags = p.flags;
  flags.config_path = p.config_path;
  flags.assignments = p.dict_assignments;
  flags.assignments.insert(flags.assignments.end(), p.flags.assignments.begin(),
                           p.flags.assignments.end());
  cli::ApplyPipelineFlags(flags, options);
}

// A CV_8UC1 image for `frame`: the array's own memory when it is uint8 grey
// with contiguous rows, else converted into *converted. Needs the GIL for the
// checks; returns the Mat to convert (`raw`) and whether conversion is due.
struct FrameView {
  cv::Mat raw;          // the array's memory as a Mat (no copy)
  bool convert = false;
  py::object keep;      // the (possibly made contiguous) array, alive while used
};

FrameView ViewFrame(const py::handle& obj) {
  if (!py::isinstance<py::array>(obj)) {
    throw py::type_error("frame: expected a numpy array, got " + TypeName(obj));
  }
  py::array a = py::reinterpret_borrow<py::array>(obj);
  const py::dtype dt = a.dtype();
  int depth = -1;
  if (dt.is(py::dtype::of<uint8_t>()) || (dt.kind() == 'u' && dt.itemsize() == 1)) depth = CV_8U;
  if (dt.kind() == 'u' && dt.itemsize() == 2) depth = CV_16U;
  if (depth < 0) {
    throw py::value_error("frame: dtype " + dt.attr("name").cast<std::string>() +
                          " not supported (expected uint8 or uint16)");
  }
  if (!dt.attr("isnative").cast<bool>()) {
    throw py::value_error("frame: byte order not native (use frame.astype(\"=u2\"))");
  }
  const auto shape_text = [&] {
    return py::str(a.attr("shape")).cast<std::string>();
  };
  int channels = 1;
  if (a.ndim() == 3) {
    channels = static_cast<int>(a.shape(2));
    if (channels != 1 && channels != 3 && channels != 4) {
      throw py::value_error("frame: shape " + shape_text() +
                            " not supported (expected H x W, H x W x 1, H x W x 3 BGR or "
                            "H x W x 4 BGRA)");
    }
  } else if (a.ndim() != 2) {
    throw py::value_error("frame: shape " + shape_text() +
                          " not supported (expected H x W grey or H x W x 3 BGR)");
  }
  if (a.shape(0) == 0 || a.shape(1) == 0) {
    throw py::value_error("frame: empty array, shape " + shape_text());
  }
  if (a.shape(0) > (1 << 20) || a.shape(1) > (1 << 20)) {
    throw py::value_error("frame: shape " + shape_text() + " too large");
  }
  const py::ssize_t item = dt.itemsize();
  const bool pixels_packed = a.strides(1) == item * channels && (a.ndim() == 2 || a.strides(2) == item);
  const bool rows_ok = a.strides(0) >= a.shape(1) * item * channels;
  if (!pixels_packed || !rows_ok) {
    a = py::module_::import("numpy").attr("ascontiguousarray")(a).cast<py::array>();
  }
  FrameView v;
  v.raw = cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)),
                  CV_MAKETYPE(depth, channels), const_cast<void*>(a.data()),
                  static_cast<size_t>(a.strides(0)));
  v.convert = !(depth == CV_8U && channels == 1);
  v.keep = a;
  return v;
}

// Converts when needed; call without the GIL (v.keep holds the array).
const cv::Mat& GrayOf(const FrameView& v, cv::Mat* converted) {
  if (!v.convert) return v.raw;
  ToGray8(v.raw, converted, "frame");
  return *converted;
}

py::object ToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

struct PyFrameResult {
  int frame = 0;
  double time_s = 0;
  std::vector<Detection> detections;
};

py::array_t<double> Boxes(const std::vector<Detection>& detections) {
  py::array_t<double> out({static_cast<py::ssize_t>(detections.size()), py::ssize_t{4}});
  auto m = out.mutable_unchecked<2>();
  for (size_t i = 0; i < detections.size(); ++i) {
    const Box& b = detections[i].box;
    m(i, 0) = b.x;
    m(i, 1) = b.y;
    m(i, 2) = b.w;
    m(i, 3) = b.h;
  }
  return out;
}

py::array_t<double> Scores(const std::vector<Detection>& detections) {
  py::array_t<double> out(static_cast<py::ssize_t>(detections.size()));
  auto m = out.mutable_unchecked<1>();
  for (size_t i = 0; i < detections.size(); ++i) m(i) = detections[i].score;
  return out;
}

class PyPipeline {
 public:
  PyPipeline(const py::object& config, const py::dict& kwargs) {
    ParsedOptions p;
    ParseConfig(config, &p);
    ParseKeywords(kwargs, &p);
    ApplyOptions(p, &options_);
    pipeline_ = std::make_unique<Pipeline>(options_.pipeline);
    tracker_ = std::make_unique<FrameTracker>(options_.pipeline);
  }

  std::vector<Detection> Process(const py::handle& frame, double time_s) {
    const FrameView view = ViewFrame(frame);
    std::vector<Detection> out;
    {
      py::gil_scoped_release release;
      std::lock_guard lock(mutex_);
      const cv::Mat& gray = GrayOf(view, &converted_);
      pipeline_->Process(gray, &result_, time_s);
      finished_.clear();  // no --tracks file here
      tracker_->Update(&result_, &finished_);
      last_frame_ = result_.frame;
      last_time_s_ = result_.time_s;
      out = result_.detections;
    }
    return out;
  }

  void Reset() {
    py::gil_scoped_release release;
    std::lock_guard lock(mutex_);
    pipeline_->Reset();
    tracker_->Reset();
  }

  py::dict StageTimes() {
    std::lock_guard lock(mutex_);
    py::dict d;
    const aerostack::StageTimes times = pipeline_->stage_times();
    for (const auto& [stage, ms] : times.totals()) d[py::str(stage)] = ms;
    return d;
  }

  py::dict Config() {
    std::lock_guard lock(mutex_);
    return ConfigDict(&options_);
  }

  static py::dict ConfigDict(cli::AllOptions* options) {
    py::dict out;
    for (OptionSet* set : options->Sets()) {
      py::dict section;
      for (const OptionField& f : set->fields()) {
        switch (f.kind) {
          case OptionField::Kind::kDouble: section[py::str(f.key)] = f.numeric(); break;
          case OptionField::Kind::kInt:
            section[py::str(f.key)] = static_cast<long long>(f.numeric());
            break;
          case OptionField::Kind::kBool: section[py::str(f.key)] = f.to_text() == "true"; break;
          default: section[py::str(f.key)] = f.to_text(); break;
        }
      }
      out[py::str(set->section())] = section;
    }
    return out;
  }

  int last_frame() const { return last_frame_; }
  double last_time_s() const { return last_time_s_; }

 private:
  cli::AllOptions options_;
  std::unique_ptr<Pipeline> pipeline_;
  std::unique_ptr<FrameTracker> tracker_;
  std::vector<TrackSummary> finished_;
  std::mutex mutex_;
  cv::Mat converted_;
  FrameResult result_;
  int last_frame_ = -1;
  double last_time_s_ = 0;
};

// One run of `aerostack detect` without outputs: detect() iterates it.
class DetectRun {
 public:
  DetectRun(const py::handle& input, const py::object& config, std::optional<int> first_frame,
            std::optional<int> max_frames, const py::dict& kwargs) {
    path_ = PathText(input, "path");
    ParsedOptions p;
    ParseConfig(config, &p);
    ParseKeywords(kwargs, &p);
    ApplyOptions(p, &options_);
    if (first_frame) options_.input.first_frame = *first_frame;
    if (max_frames) options_.input.max_frames = *max_frames;
    options_.input.Check();
    py::gil_scoped_release release;
    source_ = FrameSource::Open(path_, options_.input);
    cli::ResolveInputParameters(path_, *source_, p.flags, &options_);
    pipeline_ = std::make_unique<Pipeline>(options_.pipeline);
    tracker_ = std::make_unique<FrameTracker>(options_.pipeline);
  }

  // The next frame's result, or None at the end of the input. As in the
  // command (pipeline/runner.cc), frames are decoded on a read-ahead thread
  // and the stages overlap (pipeline.overlap_stages); the results are the
  // same, with the source's frame indices and timestamps.
  py::object Next() {
    std::optional<PyFrameResult> r;
    {
      py::gil_scoped_release release;
      std::lock_guard lock(mutex_);
      if (!done_) {
        if (!stages_) {
          reader_ = std::make_unique<ReadAhead>(source_.get(), 4);
          stages_ = std::make_unique<StageOverlap>(pipeline_.get());
          read_ = [this](cv::Mat* next, int* index, double* time_s) {
            return reader_->Next(next, index, time_s);
          };
        }
        if (stages_->Next(read_, &frame_, &result_)) {
          finished_.clear();  // no --tracks file here
          tracker_->Update(&result_, &finished_);
          r = PyFrameResult{result_.frame, result_.time_s, result_.detections};
        } else {
          // The source is idle from here on (truncation_message reads it).
          stages_.reset();
          reader_.reset();
          done_ = true;
        }
      }
    }
    if (!r) return py::none();
    return py::cast(std::move(*r));
  }

  std::string truncation_message() const {
    return source_ && source_->truncated() ? source_->truncation_message() : "";
  }
  std::string describe() const { return source_ ? source_->Describe() : ""; }
  py::dict config() { return PyPipeline::ConfigDict(&options_); }

 private:
  std::string path_;
  cli::AllOptions options_;
  std::unique_ptr<FrameSource> source_;
  std::unique_ptr<Pipeline> pipeline_;
  std::unique_ptr<FrameTracker> tracker_;
  std::vector<TrackSummary> finished_;
  // Made at the first Next(); the stages go first, then the reader.
  std::unique_ptr<ReadAhead> reader_;
  std::unique_ptr<StageOverlap> stages_;
  StageOverlap::ReadFn read_;
  bool done_ = false;
  std::mutex mutex_;
  cv::Mat frame_;
  FrameResult result_;
};

std::vector<FrameDetections> DetectionsOf(const py::handle& det, bool one_based) {
  if (py::isinstance<py::str>(det) || py::hasattr(det, "__fspath__")) {
    return ReadDetectionsFile(PathText(det, "det"), one_based);
  }
  if (!py::isinstance<py::iterable>(det)) {
    throw py::type_error("det: expected a path or an iterable of FrameResult, got " +
                         TypeName(det));
  }
  std::vector<FrameDetections> out;
  for (const auto& item : det) {
    if (!py::isinstance<PyFrameResult>(item)) {
      throw py::type_error("det: expected FrameResult items, got " + TypeName(item));
    }
    const auto& r = item.cast<const PyFrameResult&>();
    out.push_back({r.frame, r.detections});
  }
  return out;
}

py::dict Evaluate(const py::handle& gt_path, const py::handle& det, bool one_based, double iou,
                  const std::optional<std::string>& frames, const std::string& dnc_overlap,
                  const std::string& modp_convention, const std::string& dnc_classes) {
  EvaluationOptions options;
  {
    OptionSet set(EvaluationOptions::kSection);
    options.DescribeFields(&set);
    set.SetFromText("dnc_overlap", dnc_overlap);
    set.SetFromText("modp_convention", modp_convention);
  }
  options.iou_threshold = iou;
  if (frames) ParseFrameRange(*frames, "frames", &options);
  options.Check();
  GroundTruthReadOptions read;
  read.one_based = one_based;
  read.dnc_classes = ParseClassList(dnc_classes, "dnc_classes");
  const std::string gt_file = PathText(gt_path, "gt");
  const std::vector<FrameDetections> detections = DetectionsOf(det, one_based);
  SequenceEvaluation e;
  {
    py::gil_scoped_release release;
    const GroundTruth gt = ReadGroundTruth(gt_file, read);
    e = EvaluateSequence(options, gt, detections);
  }
  nlohmann::json j = ResultToJson(e.result);
  j["first_frame"] = e.first_frame;
  j["last_frame"] = e.last_frame;
  j["detections_outside_gt"] = e.detections_outside_gt;
  return ToPython(j).cast<py::dict>();
}

py::dict Simulate(const std::string& preset, int frames, int seed, const py::handle& out,
                  const std::optional<std::string>& size, const std::optional<std::string>& video,
                  bool write_frames, const std::optional<std::string>& fault,
                  const py::kwargs& kwargs) {
  SimulationOptions options;
  OptionSet set(SimulationOptions::kSection);
  options.DescribeFields(&set);
  options.preset = preset;
  options.frames = frames;
  options.seed = seed;
  if (fault) options.fault = *fault;
  if (size) {
    int w = 0, h = 0;
    if (!ParseFrameSize(*size, &w, &h)) {
      throw Error("size \"" + *size + "\": expected WIDTHxHEIGHT, e.g. 1920x1080");
    }
    options.width = w;
    options.height = h;
  }
  for (const auto& [k, v] : kwargs) {
    std::string key = py::str(k).cast<std::string>();
    if (key.find('.') == std::string::npos) key = std::string(SimulationOptions::kSection) + "." + key;
    ApplyAssignment(key + "=" + ValueText(v, key), {&set});
  }
  options.Check();
  if (!write_frames && !video) throw Error("write_frames=False needs video (otherwise nothing would be written)");
  SimulationWriteOptions write;
  write.write_frames = write_frames;
  write.video_path = video.value_or("");
  write.progress = false;
  const std::string out_dir = PathText(out, "out");
  SimulationWriteSummary s;
  {
    py::gil_scoped_release release;
    s = WriteSimulation(options, out_dir, write);
  }
  py::dict d;
  d["frames"] = s.frames;
  d["moving_boxes"] = s.moving_boxes;
  d["static_boxes"] = s.static_boxes;
  d["seconds"] = s.seconds;
  d["out"] = out_dir;
  d["width"] = options.width;
  d["height"] = options.height;
  return d;
}

void WriteCsv(const py::handle& path, const py::iterable& results, bool one_based) {
  const std::vector<FrameDetections> frames = DetectionsOf(results, false);
  const std::string file = PathText(path, "path");
  py::gil_scoped_release release;
  auto writer = MakeMotCsvWriter(file, one_based);
  for (const auto& f : frames) writer->WriteFrame(f.frame, f.detections);
  writer->Commit();
}

std::string DetectionRepr(const Detection& d) {
  return fmt::format("Detection(box=({:.2f}, {:.2f}, {:.2f}, {:.2f}), score={:.4f}, source='{}', "
                     "stack_id={}, track_id={})",
                     d.box.x, d.box.y, d.box.w, d.box.h, d.score, d.source, d.stack_id, d.id);
}

}  // namespace
}  // namespace aerostack::python

PYBIND11_MODULE(_core, m) {
  using namespace aerostack;
  using namespace aerostack::python;
  m.doc() = "aerostack: moving vehicle detection in top-view aerial video, improved by image "
            "stacking (compiled core; use the package `aerostack`).";
  // OpenCV's own warnings repeat what the one error line says (as in the command).
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const aerostack::Error& e) {
      const std::string msg = e.what();
      PyErr_SetString(IsFileError(msg) ? PyExc_OSError : PyExc_ValueError, msg.c_str());
    } catch (const aerostack::InternalError& e) {
      PyErr_SetString(PyExc_RuntimeError, (std::string("internal: ") + e.what()).c_str());
    } catch (const cv::Exception& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  py::class_<Detection>(m, "Detection",
                        "One detected vehicle: an axis-aligned box in image pixels.")
      .def_property_readonly(
          "box", [](const Detection& d) { return py::make_tuple(d.box.x, d.box.y, d.box.w, d.box.h); },
          "(x, y, w, h): top-left corner, width and height, image pixels")
      .def_property_readonly("x", [](const Detection& d) { return d.box.x; })
      .def_property_readonly("y", [](const Detection& d) { return d.box.y; })
      .def_property_readonly("w", [](const Detection& d) { return d.box.w; })
      .def_property_readonly("h", [](const Detection& d) { return d.box.h; })
      .def_readonly("score", &Detection::score,
                    "classifier confidence (detector), or 1 (segmentation)")
      .def_readonly("method", &Detection::method,
                    "\"segmentation\", \"detector\" or \"baseline-diff\"")
      .def_readonly("source", &Detection::source,
                    "\"roi\" (found in the motion ROI) or \"stack\" (in a stacked image)")
      .def_readonly("stack_id", &Detection::stack_id,
                    "id of the stack's master vector when source == \"stack\", else -1")
      .def_readonly("track_id", &Detection::id, "track id, -1 for an untracked detection")
      .def("__repr__", &DetectionRepr);

  py::class_<PyFrameResult>(m, "FrameResult", "The detections of one frame.")
      .def_readonly("frame", &PyFrameResult::frame, "0-based frame index")
      .def_readonly("time_s", &PyFrameResult::time_s, "seconds since the first frame")
      .def_readonly("detections", &PyFrameResult::detections, "list of Detection")
      .def_property_readonly("boxes", [](const PyFrameResult& r) { return Boxes(r.detections); },
                             "N x 4 float64 array of (x, y, w, h)")
      .def_property_readonly("scores", [](const PyFrameResult& r) { return Scores(r.detections); },
                             "N float64 array of scores")
      .def("__len__", [](const PyFrameResult& r) { return r.detections.size(); })
      .def("__repr__", [](const PyFrameResult& r) {
        return fmt::format("FrameResult(frame={}, time_s={:.3f}, detections=<{}>)", r.frame,
                           r.time_s, r.detections.size());
      });

  py::class_<PyPipeline>(m, "Pipeline", R"doc(
The per-frame pipeline of `aerostack detect` (motion, stacking, detection).

Pipeline(config=None, **options)

config:  None, the path of a TOML config file (as `aerostack detect --config`),
         or a dict {section: {key: value}} with the config file's sections and
         keys (see default_config()).
options: the command's named flags: method="segmentation"|"detector"|
         "baseline-diff", stacking="off"|"accumulation"|"mean"|"median",
         init="detections"|"kmeans", tracker="aerostack"|"sort"|"off",
         stack_size="100x300" or (100, 300),
         h_min=int, height=int, gsd=float (m/px), fps=float (Hz),
         threads=int (0 = all cores); and any "section.key" through
         **{"stacking.h_min": 30}.
Precedence as in the command: defaults < config < "section.key" < named.
Detections carry the track ids of the command's tracker (-1 until a track
is confirmed, and always with tracker="off").
Bad values raise ValueError with the command's message; an unreadable file
OSError.)doc")
      .def(py::init([](const py::object& config, const py::kwargs& kwargs) {
             return std::make_unique<PyPipeline>(config, kwargs);
           }),
           py::arg("config") = py::none())
      .def("process", &PyPipeline::Process, py::arg("frame"), py::arg("time_s") = -1.0,
           R"doc(
Processes the next frame and returns its detections (list of Detection).

frame:  numpy array, uint8 or uint16, H x W grey or H x W x 3 BGR (as
        cv2.imread / VideoCapture.read give it); every frame the same size.
        uint8 grey with contiguous rows is used without a copy.
time_s: the frame's timestamp in seconds since the first frame; < 0 means
        frame index / fps.
The GIL is released while the frame is processed.)doc")
      .def("reset", &PyPipeline::Reset, "Forgets all tracks and stacks (a new clip follows).")
      .def_property_readonly("stage_times", &PyPipeline::StageTimes,
                             "dict: total milliseconds per stage since the pipeline was made")
      .def_property_readonly("frame", &PyPipeline::last_frame,
                             "0-based index of the last processed frame (-1 before the first)")
      .def_property_readonly("time_s", &PyPipeline::last_time_s,
                             "timestamp of the last processed frame, seconds")
      .def_property_readonly("config", &PyPipeline::Config,
                             "dict: every option in effect, as default_config()");

  py::class_<DetectRun>(m, "_DetectRun")
      .def(py::init([](const py::handle& path, const py::object& config,
                       std::optional<int> first_frame, std::optional<int> max_frames,
                       const py::kwargs& kwargs) {
             return std::make_unique<DetectRun>(path, config, first_frame, max_frames, kwargs);
           }),
           py::arg("path"), py::arg("config") = py::none(), py::arg("first_frame") = py::none(),
           py::arg("max_frames") = py::none())
      .def("next", &DetectRun::Next)
      .def_property_readonly("truncation_message", &DetectRun::truncation_message)
      .def_property_readonly("description", &DetectRun::describe)
      .def_property_readonly("config", &DetectRun::config);

  m.def("evaluate", &Evaluate, py::arg("gt"), py::arg("det"), py::kw_only(),
        py::arg("one_based") = false, py::arg("iou") = EvaluationOptions{}.iou_threshold,
        py::arg("frames") = py::none(),
        py::arg("dnc_overlap") = std::string(ToString(EvaluationOptions{}.dnc_overlap)),
        py::arg("modp_convention") = std::string(ToString(EvaluationOptions{}.modp_convention)),
        py::arg("dnc_classes") = "motorcycle,bicycle,pedestrian",
        R"doc(
Scores detections against ground truth with the paper's metrics, as
`aerostack eval --gt GT --det DET --json`: returns a dict with tp, fp, fn,
precision, recall, f_score, n_moda, n_modp and more.

gt:  ground truth file (MOT gt or frame,x,y,w,h).
det: MOT CSV detections file, or an iterable of FrameResult (from detect()).
one_based: both files use 1-based frames. iou: minimum IoU of a match.
frames: "A:B" evaluated frame range. dnc_overlap, modp_convention,
dnc_classes: as the command's flags of the same names.)doc");

  m.def("simulate", &Simulate, py::arg("preset") = "urban", py::arg("frames") = 100,
        py::arg("seed") = 1, py::arg("out") = "sim", py::kw_only(), py::arg("size") = py::none(),
        py::arg("video") = py::none(), py::arg("write_frames") = true,
        py::arg("fault") = py::none(),
        R"doc(
Renders a synthetic top-view clip with exact ground truth into `out`, as
`aerostack simulate`: frames/, gt_moving.txt, gt_all.txt, homographies.txt,
scene.toml. Returns a dict (frames, moving_boxes, static_boxes, seconds, ...).

preset: urban|occlusion|parked|texture|overtake|turning|dense|calm|oblique.
size: "WIDTHxHEIGHT" (default 1280x720). video: also write a video (.avi:
MJPG, .mp4). fault: black|uniform|cut|frozen|dropped|blur|fast_rotation|zoom.
Further keywords set [simulation] keys (see default_config of the command:
`aerostack simulate --set key=value`).)doc");

  m.def("default_config", [] {
    cli::AllOptions options;
    return PyPipeline::ConfigDict(&options);
  }, "Every option of the command's config file with its default: {section: {key: value}}.");

  m.def("write_csv", &WriteCsv, py::arg("path"), py::arg("results"), py::kw_only(),
        py::arg("one_based") = false,
        R"doc(
Writes FrameResults as MOTChallenge CSV (frame,id,x,y,w,h,conf,-1,-1,-1),
byte for byte as `aerostack detect --out` does.)doc");

  m.attr("__version__") = "0.1.0";
}
