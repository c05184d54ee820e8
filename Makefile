# The two fresh-machine commands (see README.md):
#   make demo   installs, builds the aerostack binary (and only the libraries it
#               links) and runs the main job on a built-in simulated clip
#   make test   installs, builds everything (tests, benchmarks) and runs the suite
.PHONY: demo test test-asan build build-demo clean

JOBS ?= $(shell nproc)

build:
	scripts/setup.sh

build-demo:
	TARGETS=aerostack scripts/setup.sh

demo: build-demo
	build/bin/aerostack demo --out demo_output

test: build
	cd build && ctest --output-on-failure -j $(JOBS)

test-asan:
	BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo CMAKE_ARGS="-DAEROSTACK_SANITIZE=ON -DAEROSTACK_BUILD_BENCH=OFF" scripts/setup.sh
	cd build-asan && ASAN_OPTIONS=detect_leaks=0:halt_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS) -LE slow

clean:
	rm -rf build build-asan
