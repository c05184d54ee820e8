#include "aerostack/io/frame_source.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include <fmt/core.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {

namespace fs = std::filesystem;

void FrameSourceOptions::DescribeFields(OptionSet* set) {
  set->Add("fps", &fps, "frame rate in Hz; 0 = from the container (videos) or 25",
           Range{0.0, 1000.0});
  set->Add("first_frame", &first_frame, "first frame to process (0-based)", Range{0, 1e9});
  set->Add("max_frames", &max_frames, "number of frames to process; 0 = all", Range{0, 1e9});
  set->Add("max_decode_failures", &max_decode_failures,
           "consecutive video frames that fail to decode after which the video has ended",
           Range{1, 1e9});
}

void FrameSourceOptions::Check() const { CheckFields(*this); }

void ToGray8(const cv::Mat& in, cv::Mat* out, const std::string& what) {
  if (in.empty()) throw Error(what + ": empty image");
  cv::Mat grey;
  switch (in.channels()) {
    case 1: grey = in; break;
    case 3: cv::cvtColor(in, grey, cv::COLOR_BGR2GRAY); break;
    case 4: cv::cvtColor(in, grey, cv::COLOR_BGRA2GRAY); break;
    default:
      throw Error(fmt::format("{}: unsupported image with {} channels", what, in.channels()));
  }
  switch (grey.depth()) {
    case CV_8U:
      if (grey.data == in.data) grey.copyTo(*out); else *out = grey;
      break;
    case CV_16U: grey.convertTo(*out, CV_8U, 255.0 / 65535.0); break;
    case CV_32F:
    case CV_64F: grey.convertTo(*out, CV_8U, 255.0); break;
    default: throw Error(what + ": unsupported pixel depth");
  }
}

bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) &&
        std::isdigit(static_cast<unsigned char>(b[j]))) {
      size_t i2 = i, j2 = j;
      while (i2 < a.size() && a[i2] == '0') ++i2;
      while (j2 < b.size() && b[j2] == '0') ++j2;
      size_t ie = i2, je = j2;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      if (ie - i2 != je - j2) return ie - i2 < je - j2;
      const int c = a.compare(i2, ie - i2, b, j2, je - j2);
      if (c != 0) return c < 0;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

namespace {

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff" ||
         ext == ".pgm" || ext == ".ppm" || ext == ".bmp";
}

// Frames from a list of image files (a folder or an expanded pattern). A
// file that does not decode is skipped; one that cannot be opened, or a
// frame of another size than the first, is an error.
class ImageListSource : public FrameSource {
 public:
  ImageListSource(std::vector<std::string> files, std::string description, double fps)
      : files_(std::move(files)), description_(std::move(description)), fps_(fps) {
    cv::Mat first;
    while (position_ < files_.size() && !Load(position_, &first)) {
      AddToRanges(static_cast<int>(position_++), &skipped_);
    }
    if (first.empty()) {
      if (files_.size() == 1) {
        throw Error(files_[0] + ": cannot read image (not an image or corrupt)");
      }
      throw Error(
          fmt::format("{}: none of its {} image files decodes", description_, files_.size()));
    }
    size_ = first.size();
    first_ = std::move(first);
  }

  bool Read(cv::Mat* gray) override {
    if (!first_.empty()) {
      *gray = std::move(first_);
      first_.release();
    } else {
      for (;;) {
        if (position_ >= files_.size()) return false;
        if (Load(position_, gray)) break;
        AddToRanges(static_cast<int>(position_++), &skipped_);
      }
      if (gray->size() != size_) {
        throw Error(fmt::format("{}: frame size {}x{} differs from the first frame's {}x{}",
                                files_[position_], gray->cols, gray->rows, size_.width,
                                size_.height));
      }
    }
    index_ = static_cast<int>(position_++);
    time_s_ = index_ / fps_;
    ++next_index_;
    return true;
  }
  long long frame_count() const override { return static_cast<long long>(files_.size()); }
  double fps() const override { return fps_; }
  cv::Size frame_size() const override { return size_; }
  std::string Describe() const override {
    return fmt::format("{} ({} frames, {}x{}, {} Hz)", description_, files_.size(), size_.width,
                       size_.height, fps_);
  }
  void set_sidecar(std::string dir) { sidecar_dir_ = std::move(dir); }

 private:
  // False if file i does not decode as an image.
  bool Load(size_t i, cv::Mat* gray) const {
    cv::Mat img = cv::imread(files_[i], cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
    if (img.empty()) {
      CheckReadable(files_[i]);  // names a permission problem as one
      return false;
    }
    ToGray8(img, gray, files_[i]);
    return true;
  }
  std::vector<std::string> files_;
  std::string description_;
  double fps_;
  size_t position_ = 0;  // next file to read
  cv::Size size_;
  cv::Mat first_;
};

// Frames of a video file through OpenCV's FFmpeg backend. A read that fails
// consumes the undecodable frame (OpenCV sends each packet to the decoder
// once), so the next frame that decodes has the next index. Past the end of
// the file a read fails at once (~0.2 us), so the video ends after
// max_decode_failures such reads.
class VideoFileSource : public FrameSource {
 public:
  VideoFileSource(const std::string& path, const FrameSourceOptions& options)
      : path_(path), max_failures_(options.max_decode_failures) {
    {
      std::ifstream probe(path, std::ios::binary);
      if (!probe) throw Error(path + ": cannot open file for reading");
      probe.seekg(0, std::ios::end);
      if (probe.tellg() <= 0) throw Error(path + ": file is empty");
    }
    RouteFfmpegLog();
    log_start_ = FfmpegLogTotals();
    if (!capture_.open(path, cv::CAP_FFMPEG) || !capture_.isOpened()) {
      throw Error(path + ": not a readable video (unknown format or corrupt file)");
    }
    const double container_fps = capture_.get(cv::CAP_PROP_FPS);
    fps_ = options.fps > 0 ? options.fps
                           : (std::isfinite(container_fps) && container_fps > 0 ? container_fps : 25.0);
    const double n = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    total_ = std::isfinite(n) && n > 0 && n < 1e9 ? static_cast<long long>(n) : -1;
    if (!Decode(&raw_, &first_index_, &first_ms_)) {
      throw Error(path + ": video holds no decodable frame");
    }
    ToGray8(raw_, &first_, path);
    size_ = first_.size();
  }

  bool Read(cv::Mat* gray) override {
    if (!first_.empty()) {
      *gray = std::move(first_);
      first_.release();
      Deliver(first_index_, first_ms_);
      return true;
    }
    int index = 0;
    double ms = 0;
    if (ended_ || !Decode(&raw_, &index, &ms)) {
      // The announced count of some containers (Matroska, VFR) is only
      // duration * fps, so the timestamps must show the missing end too.
      if (total_ > 0 && index_ < total_ - 1 && time_s_ + kGapFactor / fps_ < total_ / fps_ &&
          !truncated_) {
        truncated_ = true;
        truncation_message_ = fmt::format(
            "{}: video ended after frame {} of {} announced: frames {}-{} did not decode "
            "(truncated or damaged file); processed the frames that decoded",
            path_, index_, total_, index_ + 1, total_ - 1);
      }
      return false;
    }
    ToGray8(raw_, gray, path_);
    Deliver(index, ms);
    return true;
  }
  long long frame_count() const override { return total_; }
  double fps() const override { return fps_; }
  cv::Size frame_size() const override { return size_; }
  std::string Describe() const override {
    return fmt::format("video {} ({}x{}, {} Hz, {} frames announced)", path_, size_.width,
                       size_.height, fps_, total_);
  }
  FfmpegLogCounts decoder_log() const override { return FfmpegLogSince(log_start_); }

 private:
  // Reads up to the next frame that decodes (with its index and timestamp,
  // ms); false at the end. Failed frames before it are added to skipped_.
  bool Decode(cv::Mat* raw, int* index, double* ms) {
    const int start = position_;
    for (int failures = 0;;) {
      const bool ok = capture_.read(*raw) && !raw->empty() &&
                      (size_.empty() || raw->size() == size_);
      const int at = position_++;
      if (ok) {
        for (int i = start; i < at; ++i) AddToRanges(i, &skipped_);
        *index = at;
        *ms = capture_.get(cv::CAP_PROP_POS_MSEC);
        return true;
      }
      if (++failures >= max_failures_) {
        ended_ = true;
        return false;
      }
    }
  }

  // Makes frame `index` the current one with time from `ms`.
  void Deliver(int index, double ms) {
    double t = ms / 1000.0;
    if (index_ < 0) origin_s_ = t - index / fps_;  // the first frame decides where frame 0 lies
    t -= origin_s_;
    if (!std::isfinite(t) || (index_ >= 0 && !(t > time_s_)) || (index_ < 0 && t < 0)) {
      t = index_ >= 0 ? time_s_ + (index - index_) / fps_ : index / fps_;
      ++timestamps_repaired_;
    }
    index_ = index;
    time_s_ = t;
    ++next_index_;
  }

  std::string path_;
  int max_failures_;
  FfmpegLogCounts log_start_;
  cv::VideoCapture capture_;
  cv::Mat first_, raw_;
  int first_index_ = 0;
  double first_ms_ = 0;
  double fps_ = 25;
  long long total_ = -1;
  cv::Size size_;
  int position_ = 0;  // index of the next frame the decoder returns
  bool ended_ = false;
  double origin_s_ = 0;
};

// Applies first_frame / max_frames on top of another source: delivers the
// frames with index in [first, first + max_frames), indices and times taken
// relative to frame `first`.
class RangeSource : public FrameSource {
 public:
  RangeSource(std::unique_ptr<FrameSource> inner, int first, int max_frames)
      : inner_(std::move(inner)), first_(first), max_(max_frames) {
    sidecar_dir_ = inner_->sidecar_dir();
    do {
      if (!inner_->Read(&pending_)) {
        throw Error(fmt::format("{}: first_frame {} is beyond the end ({} frames)",
                                inner_->Describe(), first_, inner_->frame_index() + 1));
      }
    } while (inner_->frame_index() < first_);
    origin_s_ = inner_->frame_time_s() - (inner_->frame_index() - first_) / inner_->fps();
  }
  bool Read(cv::Mat* gray) override {
    if (!pending_.empty()) {
      *gray = std::move(pending_);
      pending_.release();
    } else {
      if (max_ > 0 && index_ >= max_ - 1) return false;
      if (!inner_->Read(gray)) {
        truncated_ = inner_->truncated();
        truncation_message_ = inner_->truncation_message();
        Sync();
        return false;
      }
    }
    const int index = inner_->frame_index() - first_;
    if (max_ > 0 && index >= max_) return false;
    index_ = index;
    time_s_ = inner_->frame_time_s() - origin_s_;
    ++next_index_;
    Sync();
    return true;
  }
  long long frame_count() const override {
    long long n = inner_->frame_count();
    if (n >= 0) n = std::max(0LL, n - first_);
    if (max_ > 0) n = n < 0 ? max_ : std::min<long long>(n, max_);
    return n;
  }
  double fps() const override { return inner_->fps(); }
  cv::Size frame_size() const override { return inner_->frame_size(); }
  std::string Describe() const override { return inner_->Describe(); }
  FfmpegLogCounts decoder_log() const override { return inner_->decoder_log(); }

 private:
  // Takes the inner source's skipped frames inside the range, shifted.
  void Sync() {
    timestamps_repaired_ = inner_->timestamps_repaired();
    const long long n = CountFrames(inner_->skipped());
    if (n == synced_skipped_) return;
    synced_skipped_ = n;
    skipped_.clear();
    const int end = max_ > 0 ? first_ + max_ - 1 : std::numeric_limits<int>::max();
    for (const FrameRange& r : inner_->skipped()) {
      const int a = std::max(r.first, first_), b = std::min(r.last, end);
      if (a <= b) skipped_.push_back({a - first_, b - first_});
    }
  }
  std::unique_ptr<FrameSource> inner_;
  int first_, max_;
  cv::Mat pending_;
  double origin_s_ = 0;
  long long synced_skipped_ = 0;
};

std::vector<std::string> ListImages(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file() && IsImageFile(entry.path())) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
    return NaturalLess(fs::path(a).filename().string(), fs::path(b).filename().string());
  });
  return files;
}

}  // namespace

void CheckReadable(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) {
    throw Error(fmt::format("{}: cannot open for reading ({})", path, std::strerror(errno)));
  }
  std::fclose(f);
}

std::unique_ptr<FrameSource> FrameSource::Open(const std::string& input,
                                               const FrameSourceOptions& options) {
  options.Check();
  const double folder_fps = options.fps > 0 ? options.fps : 25.0;
  std::unique_ptr<FrameSource> source;
  std::error_code ec;
  if (input.find('%') != std::string::npos) {
    std::vector<std::string> files;
    for (int i = 0;; ++i) {
      char buf[4096];
      const int n = std::snprintf(buf, sizeof(buf), input.c_str(), i);
      if (n <= 0 || n >= static_cast<int>(sizeof(buf))) throw Error(input + ": bad frame pattern");
      if (!fs::exists(buf, ec)) {
        if (i == 0) {
          // Allow 1-based numbering.
          continue;
        }
        break;
      }
      files.emplace_back(buf);
    }
    if (files.empty()) throw Error(input + ": no frame matches the pattern");
    source = std::make_unique<ImageListSource>(std::move(files), "pattern " + input, folder_fps);
  } else if (!fs::exists(input, ec)) {
    throw Error(input + ": no such file or directory");
  } else if (fs::is_directory(input, ec)) {
    fs::path dir(input);
    std::vector<std::string> files = ListImages(dir);
    std::optional<std::string> sidecar;
    if (files.empty() && fs::is_directory(dir / "frames", ec)) {
      sidecar = dir.string();
      files = ListImages(dir / "frames");
    }
    if (files.empty()) throw Error(input + ": folder holds no image files");
    auto list = std::make_unique<ImageListSource>(std::move(files), "folder " + input, folder_fps);
    if (sidecar) list->set_sidecar(*sidecar);
    source = std::move(list);
  } else {
    fs::path p(input);
    CheckReadable(input);
    if (IsImageFile(p)) {
      source = std::make_unique<ImageListSource>(std::vector<std::string>{input}, "image " + input,
                                                 folder_fps);
    } else {
      source = std::make_unique<VideoFileSource>(input, options);
    }
  }
  if (options.first_frame > 0 || options.max_frames > 0) {
    source = std::make_unique<RangeSource>(std::move(source), options.first_frame,
                                           options.max_frames);
  }
  return source;
}

}  // namespace aerostack
