// Fuzzes the frame sources on damaged files. The first input byte picks the
// input kind, the rest is the file:
//   0 png, 1 jpg, 2 tif: an image folder holding a valid first frame and the
//     input as the second (a damaged PNG/JPEG/TIFF);
//   3 png pattern: the same files through "%d.png";
//   4 avi, 5 mp4, 6 mkv: the input as a video file (the seed corpus holds
//     small valid clips, so mutations are damaged clips).
// Every input either opens and reads to its end or throws aerostack::Error;
// nothing else (no crash, hang or other exception). Delivered frames are
// CV_8UC1 of the announced size with increasing indices and times, and the
// skipped ranges are ordered and hold no delivered frame.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "aerostack/io/frame_source.h"
#include "aerostack/util/error.h"
#include "aerostack/util/logging.h"

namespace {

namespace fs = std::filesystem;

const std::string& WorkDir() {
  static const std::string dir = [] {
    const fs::path base = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    const fs::path d = base / ("aerostack_fuzz_frame_source_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d.string();
  }();
  return dir;
}

void WriteFile(const std::string& path, const uint8_t* data, size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

void Check(bool ok) {
  if (!ok) __builtin_trap();
}

void ReadAll(const std::string& input) {
  aerostack::FrameSourceOptions options;
  options.max_decode_failures = 64;  // keeps each input fast; the logic is the same
  auto source = aerostack::FrameSource::Open(input, options);
  cv::Mat frame;
  int last_index = -1;
  double last_time = -1;
  std::vector<int> delivered;
  while (source->Read(&frame)) {
    Check(frame.type() == CV_8UC1 && frame.size() == source->frame_size());
    Check(source->frame_index() > last_index);
    Check(source->frame_time_s() > last_time || (last_index < 0 && source->frame_time_s() >= 0));
    last_index = source->frame_index();
    last_time = source->frame_time_s();
    delivered.push_back(last_index);
  }
  int previous_last = -1;
  size_t d = 0;
  for (const aerostack::FrameRange& r : source->skipped()) {
    Check(r.first > previous_last && r.last >= r.first);
    previous_last = r.last;
    while (d < delivered.size() && delivered[d] < r.first) ++d;
    Check(d == delivered.size() || delivered[d] > r.last);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  aerostack::SetLogLevel(aerostack::LogLevel::kError);
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  if (size < 1) return 0;
  const int kind = data[0] % 7;
  static const char* const kExt[] = {".png", ".jpg", ".tif", ".png", ".avi", ".mp4", ".mkv"};
  const std::string dir = WorkDir() + "/k" + std::to_string(kind);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string input;
  if (kind <= 3) {
    cv::imwrite(dir + "/0" + kExt[kind], cv::Mat(24, 32, CV_8UC1, cv::Scalar(90)));
    WriteFile(dir + "/1" + kExt[kind], data + 1, size - 1);
    input = kind == 3 ? dir + "/%d.png" : dir;
  } else {
    input = dir + "/clip" + kExt[kind];
    WriteFile(input, data + 1, size - 1);
  }
  try {
    ReadAll(input);
  } catch (const aerostack::Error&) {
  }
  return 0;
}
