#include "aerostack/io/frame_source.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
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

// Frames from a list of image files (a folder or an expanded pattern).
class ImageListSource : public FrameSource {
 public:
  ImageListSource(std::vector<std::string> files, std::string description, double fps)
      : files_(std::move(files)), description_(std::move(description)), fps_(fps) {
    cv::Mat first;
    Load(0, &first);
    size_ = first.size();
    first_ = std::move(first);
  }

  bool Read(cv::Mat* gray) override {
    if (next_index_ >= static_cast<int>(files_.size())) return false;
    if (next_index_ == 0 && !first_.empty()) {
      first_.copyTo(*gray);
      first_.release();
    } else {
      Load(next_index_, gray);
      if (gray->size() != size_) {
        throw Error(fmt::format("{}: frame size {}x{} differs from the first frame's {}x{}",
                                files_[next_index_], gray->cols, gray->rows, size_.width,
                                size_.height));
      }
    }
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
  void Load(int i, cv::Mat* gray) const {
    cv::Mat img = cv::imread(files_[i], cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
    if (img.empty()) {
      CheckReadable(files_[i]);  // names a permission problem as one
      throw Error(files_[i] + ": cannot read image (not an image or corrupt)");
    }
    ToGray8(img, gray, files_[i]);
  }
  std::vector<std::string> files_;
  std::string description_;
  double fps_;
  cv::Size size_;
  cv::Mat first_;
};

class VideoFileSource : public FrameSource {
 public:
  VideoFileSource(const std::string& path, const FrameSourceOptions& options) : path_(path) {
    {
      std::ifstream probe(path, std::ios::binary);
      if (!probe) throw Error(path + ": cannot open file for reading");
      probe.seekg(0, std::ios::end);
      if (probe.tellg() <= 0) throw Error(path + ": file is empty");
    }
    if (!capture_.open(path, cv::CAP_FFMPEG) || !capture_.isOpened()) {
      throw Error(path + ": not a readable video (unknown format or corrupt file)");
    }
    const double container_fps = capture_.get(cv::CAP_PROP_FPS);
    fps_ = options.fps > 0 ? options.fps
                           : (std::isfinite(container_fps) && container_fps > 0 ? container_fps : 25.0);
    const double n = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    total_ = std::isfinite(n) && n > 0 ? static_cast<long long>(n) : -1;
    cv::Mat first;
    if (!capture_.read(first) || first.empty()) {
      throw Error(path + ": video holds no decodable frame");
    }
    ToGray8(first, &first_, path);
    size_ = first_.size();
  }

  bool Read(cv::Mat* gray) override {
    if (!first_.empty()) {
      first_.copyTo(*gray);
      first_.release();
      ++next_index_;
      return true;
    }
    if (!capture_.read(raw_) || raw_.empty()) {
      if (total_ > 0 && next_index_ < total_ - 1) {
        truncated_ = true;
        truncation_message_ = fmt::format(
            "{}: video ended at frame {} of {} announced (truncated or corrupt); processed the "
            "frames that decoded",
            path_, next_index_, total_);
      }
      return false;
    }
    if (raw_.size() != size_) {
      throw Error(fmt::format("{}: frame {} has size {}x{}, expected {}x{}", path_, next_index_,
                              raw_.cols, raw_.rows, size_.width, size_.height));
    }
    ToGray8(raw_, gray, path_);
    ++next_index_;
    return true;
  }
  long long frame_count() const override { return total_; }
  double fps() const override { return fps_; }
  cv::Size frame_size() const override { return size_; }
  std::string Describe() const override {
    return fmt::format("video {} ({}x{}, {} Hz, {} frames announced)", path_, size_.width,
                       size_.height, fps_, total_);
  }

 private:
  std::string path_;
  cv::VideoCapture capture_;
  cv::Mat first_, raw_;
  double fps_ = 25;
  long long total_ = -1;
  cv::Size size_;
};

// Applies first_frame / max_frames on top of another source.
class RangeSource : public FrameSource {
 public:
  RangeSource(std::unique_ptr<FrameSource> inner, int first, int max_frames)
      : inner_(std::move(inner)), first_(first), max_(max_frames) {
    sidecar_dir_ = inner_->sidecar_dir();
    cv::Mat skip;
    for (int i = 0; i < first_; ++i) {
      if (!inner_->Read(&skip)) {
        throw Error(fmt::format("{}: first_frame {} is beyond the end ({} frames)",
                                inner_->Describe(), first_, i));
      }
    }
  }
  bool Read(cv::Mat* gray) override {
    if (max_ > 0 && next_index_ >= max_) return false;
    if (!inner_->Read(gray)) {
      truncated_ = inner_->truncated();
      truncation_message_ = inner_->truncation_message();
      return false;
    }
    ++next_index_;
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

 private:
  std::unique_ptr<FrameSource> inner_;
  int first_, max_;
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
