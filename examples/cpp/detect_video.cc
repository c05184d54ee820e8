// Reads a video (or an image folder, or a pattern like frames/%05d.png),
// runs the pipeline frame by frame and prints one line per detection:
//   frame,x,y,w,h,score,source
//   detect_video INPUT [segmentation|detector|baseline-diff]
#include <cstdio>
#include <exception>

#include "aerostack/io/frame_source.h"
#include "aerostack/pipeline/pipeline.h"
#include "aerostack/util/error.h"

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: %s INPUT [segmentation|detector|baseline-diff]\n", argv[0]);
    return 2;
  }
  try {
    aerostack::PipelineConfig config;  // every stage's defaults
    if (argc == 3 && !aerostack::FromString(argv[2], &config.pipeline.method)) {
      throw aerostack::Error(std::string("unknown method \"") + argv[2] + "\"");
    }
    auto source = aerostack::FrameSource::Open(argv[1]);
    if (source->fps() > 0) config.pipeline.fps = source->fps();
    aerostack::Pipeline pipeline(config);
    cv::Mat gray;
    aerostack::FrameResult result;
    while (source->Read(&gray)) {
      pipeline.Process(gray, &result);
      for (const aerostack::Detection& d : result.detections) {
        std::printf("%d,%.2f,%.2f,%.2f,%.2f,%.4f,%s\n", result.frame, d.box.x, d.box.y, d.box.w,
                    d.box.h, d.score, d.source.c_str());
      }
    }
  } catch (const aerostack::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: internal: %s\n", e.what());
    return 3;
  }
  return 0;
}
