// Frame sources: video files (OpenCV/FFmpeg), image folders and printf-style
// patterns. Every frame is delivered as 8-bit single-channel grey, converted
// once here (colour: BGR->grey; 16-bit: scaled by 255/65535). Frame indices
// are 0-based positions in the input (relative to first_frame).
//
// Damaged input: a video frame or image file that does not decode is
// skipped and counted (skipped()), and reading goes on; a skipped frame
// leaves a gap in the indices. A video ends after max_decode_failures
// failed reads in a row (reads past the end of a file fail at once, so this
// costs well under a millisecond). Each frame carries its
// timestamp (frame_time_s()): the decoder's for videos, index / fps for
// images.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "aerostack/io/ffmpeg_log.h"
#include "aerostack/io/frame_timing.h"

namespace aerostack {

struct FrameSourceOptions {
  static constexpr const char* kSection = "input";
  // Frame rate in Hz; 0 = take it from the container (videos) or 25 Hz.
  double fps = 0.0;
  // First frame to deliver (0-based) and the number of frames (0 = all).
  int first_frame = 0;
  int max_frames = 0;
  // Consecutive video frames that fail to decode after which the video is
  // taken to have ended [GUESS: 40 s of undecodable video at 25 Hz is still
  // read past; a failed read past the end of a file returns at once, so a
  // dead stream ends in well under a second].
  int max_decode_failures = 1000;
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

  // Reads the next frame that decodes as CV_8UC1, skipping (and counting)
  // those that do not. Returns false at the end of the input; truncated()
  // then says whether the input ended before its announced frame count.
  virtual bool Read(cv::Mat* gray) = 0;

  // Index of the frame that the last successful Read() returned: its
  // position in the input, counting skipped frames.
  int frame_index() const { return index_ >= 0 ? index_ : next_index_ - 1; }
  // Timestamp of that frame, seconds since frame 0: the decoder's
  // presentation time for videos, index / fps for images. Always increasing:
  // a video timestamp that is missing or not after the previous frame's is
  // replaced by the previous one plus the index step / fps (and counted in
  // timestamps_repaired()).
  double frame_time_s() const { return time_s_ >= 0 ? time_s_ : frame_index() / fps(); }
  // Announced number of frames (after first_frame/max_frames), or -1.
  virtual long long frame_count() const = 0;
  virtual double fps() const = 0;
  virtual cv::Size frame_size() const = 0;
  // Human-readable description ("video egTest01.mp4 480x360 25 Hz").
  virtual std::string Describe() const = 0;
  // Frames that failed to decode and were skipped (index ranges, in order).
  // A video's undecodable frames after its last decoded one are not listed;
  // they make it truncated().
  const std::vector<FrameRange>& skipped() const { return skipped_; }
  // Video timestamps replaced as described at frame_time_s().
  long long timestamps_repaired() const { return timestamps_repaired_; }
  // FFmpeg log lines while this video source was open (see ffmpeg_log.h);
  // zero for images.
  virtual FfmpegLogCounts decoder_log() const { return {}; }
  // True if the input ended before frame_count() because frames did not
  // decode; truncation_message() then says where, in one line.
  bool truncated() const { return truncated_; }
  const std::string& truncation_message() const { return truncation_message_; }
  // Folder where ground truth written by `aerostack simulate` would sit, if
  // the input is such a folder.
  const std::optional<std::string>& sidecar_dir() const { return sidecar_dir_; }

 protected:
  // Frames delivered so far. A source that knows its frames' indices and
  // times sets index_ and time_s_ with each frame; one that leaves them at
  // -1 numbers its frames next_index_ - 1 at index / fps.
  int next_index_ = 0;
  int index_ = -1;
  double time_s_ = -1;
  std::vector<FrameRange> skipped_;
  long long timestamps_repaired_ = 0;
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
