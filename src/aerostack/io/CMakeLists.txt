# libavutil: FFmpeg's log callback (ffmpeg_log.h); the same shared library
# OpenCV's video backend logs through.
pkg_check_modules(LIBAVUTIL REQUIRED IMPORTED_TARGET libavutil)

aerostack_add_library(NAME io
  SOURCES text_fields.cc frame_source.cc frame_timing.cc ffmpeg_log.cc ground_truth.cc
          detections.cc homography_io.cc config.cc toml_util.cc
  DEPS aerostack_geometry aerostack_util opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
       nlohmann_json::nlohmann_json PkgConfig::TOMLPP PkgConfig::LIBAVUTIL)

aerostack_add_test(NAME io/frame_source_test SOURCES frame_source_test.cc DEPS aerostack_io)
aerostack_add_test(NAME io/formats_test SOURCES formats_test.cc DEPS aerostack_io)
aerostack_add_test(NAME io/config_test SOURCES config_test.cc DEPS aerostack_io)
aerostack_add_test(NAME io/frame_timing_test SOURCES frame_timing_test.cc DEPS aerostack_io)
aerostack_add_test(NAME io/ffmpeg_log_test SOURCES ffmpeg_log_test.cc DEPS aerostack_io)
