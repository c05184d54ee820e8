# The two fresh-machine commands (see README.md):
#   make demo   installs, builds and runs the main job on a built-in simulated clip
#   make test   installs, builds and runs the whole test suite
.PHONY: demo test test-asan build clean

JOBS ?= $(shell nproc)

build:
	scripts/setup.sh

demo: build
	build/bin/aerostack demo --out demo_output

test: build
	cd build && ctest --output-on-failure -j $(JOBS)

test-asan:
	BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo CMAKE_ARGS="-DAEROSTACK_SANITIZE=ON -DAEROSTACK_BUILD_BENCH=OFF" scripts/setup.sh
	cd build-asan && ASAN_OPTIONS=detect_leaks=0:halt_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS) -LE slow

clean:
	rm -rf build build-asan
