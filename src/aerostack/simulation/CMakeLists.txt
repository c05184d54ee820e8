# Simulation stage: links only util, geometry, io and OpenCV (never an
# algorithm stage), so its ground truth cannot share a bug with the code
# under test.
aerostack_add_library(NAME simulation
  SOURCES raster.cc scene_presets.cc world.cc road_network.cc ground_texture.cc traffic.cc
          vehicle_shapes.cc simulator.cc sequence_writer.cc world_internal.h
  DEPS aerostack_io aerostack_geometry aerostack_util opencv_core opencv_imgproc opencv_imgcodecs
       opencv_videoio)

aerostack_add_test(NAME simulation/raster_test SOURCES raster_test.cc DEPS aerostack_simulation)
aerostack_add_test(NAME simulation/simulator_test SOURCES simulator_test.cc
  DEPS aerostack_simulation)
aerostack_add_test(NAME simulation/simulator_slow_test SOURCES simulator_slow_test.cc
  DEPS aerostack_simulation LABELS slow)
aerostack_add_test(NAME simulation/sequence_writer_test SOURCES sequence_writer_test.cc
  DEPS aerostack_simulation)
aerostack_add_test(NAME simulation/world_test SOURCES world_test.cc DEPS aerostack_simulation)
