// Frame sources: video files (OpenCV/FFmpeg), image folders and printf-style
// patterns. Every frame is delivered as 8-bit single-channel grey, converted
// once here (colour: BGR->grey; 16-bit: scaled by 255/65535). Frame indices
// are 0-based.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>

namespace aerostack {

struct FrameSourceOptions {
  static constexpr const char* kSection = "input";
  // Frame rate in Hz; 0 = take it from the container (videos) or 25 Hz.
  double fps = 0.0;
  // First frame to deliver (0-based) and the number of frames (0 = all).
  int first_frame = 0;
  int max_frames = 0;
  void DescribeFields(class OptionSet* set);
  void Check() const;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // Opens a video file, an image folder (png/jpg/jpeg/tif/tiff/pgm/ppm/bmp in
  // natural order; a folder that holds a "frames/" subfolder, as written by
  // `aerostack simulate`, uses that), or a pattern containing a printf
  // conversion ("frames/%05d.png"). Throws aerostack::Error with one line
  // naming the input if it cannot be opened or holds no frames.
  static std::unique_ptr<FrameSource> Open(const std::string& input,
                                           const FrameSourceOptions& options = {});

  // Reads the next frame as CV_8UC1. Returns false at the end of the input.
  // A frame that fails to decode before the announced end ends the input
  // too; truncated() then says so and the caller warns.
  virtual bool Read(cv::Mat* gray) = 0;

  // Index of the frame that the last successful Read() returned.
  int frame_index() const { return next_index_ - 1; }
  // Announced number of frames (after first_frame/max_frames), or -1.
  virtual long long frame_count() const = 0;
  virtual double fps() const = 0;
  virtual cv::Size frame_size() const = 0;
  // Human-readable description ("video egTest01.mp4 480x360 25 Hz").
  virtual std::string Describe() const = 0;
  // True if the input ended before frame_count() because of a decode error.
  bool truncated() const { return truncated_; }
  const std::string& truncation_message() const { return truncation_message_; }
  // Folder where ground truth written by `aerostack simulate` would sit, if
  // the input is such a folder.
  const std::optional<std::string>& sidecar_dir() const { return sidecar_dir_; }

 protected:
  int next_index_ = 0;
  bool truncated_ = false;
  std::string truncation_message_;
  std::optional<std::string> sidecar_dir_;
};

// Converts any 1/3/4-channel 8/16-bit or float image to 8-bit grey.
// Throws aerostack::Error for unsupported types, naming `what`.
void ToGray8(const cv::Mat& in, cv::Mat* out, const std::string& what);

// Throws aerostack::Error "PATH: cannot open for reading (REASON)" unless
// `path` opens for reading (so a permission problem is named as one, not as
// a corrupt file).
void CheckReadable(const std::string& path);

// Sorts file names so that "f2.png" < "f10.png".
bool NaturalLess(const std::string& a, const std::string& b);

}  // namespace aerostack
