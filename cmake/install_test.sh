#!/usr/bin/env bash
# install/package_test (registered in cmake/AerostackInstall.cmake):
#   install_test.sh BUILD_DIR SOURCE_DIR BUILT_BINARY [PYTHON]
# Installs BUILD_DIR into a temporary prefix and moves the prefix elsewhere, so
# nothing may depend on the source, build or install location. Then
#  - the installed command finds its model and writes the built command's CSV;
#  - without the model it fails with one line naming AEROSTACK_DATA_DIR, and
#    with AEROSTACK_DATA_DIR pointing at the model it works again;
#  - examples/cpp builds against the prefix with find_package(aerostack) and
#    prints the same detections;
#  - with PYTHON (an interpreter), the installed Python module gives the
#    same CSV.
set -euo pipefail
build=$(realpath "$1") src=$(realpath "$2") built=$(realpath "$3") python=${4:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
unset AEROSTACK_DATA_DIR

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
mv "$tmp/prefix" "$tmp/moved"
P=$tmp/moved
for f in bin/aerostack include/aerostack/pipeline/pipeline.h include/aerostack/util/options.h \
         lib/cmake/aerostack/aerostackConfig.cmake lib/cmake/aerostack/aerostackTargets.cmake \
         share/aerostack/vehicle_detector.model; do
  [ -e "$P/$f" ] || fail "$f not installed"
done
[ ! -e "$P/include/aerostack/cli" ] || fail "the command's private headers were installed"
if grep -rl -e "$src" -e "$build" "$P/lib/cmake"; then
  fail "the CMake package names the source or build tree"
fi
echo "installed into a prefix, moved to $P"

cd "$tmp"
"$built" simulate --preset urban --frames 30 --seed 2 --size 640x360 --out clip \
    --no-frames --video clip.avi --no-progress > /dev/null
"$built" detect clip.avi --gsd 0.3 --tracker off --method detector --out built.csv --no-progress > /dev/null
[ "$(wc -l < built.csv)" -gt 30 ] || fail "the clip gave too few detections"
"$P/bin/aerostack" detect clip.avi --gsd 0.3 --tracker off --method detector --out installed.csv --no-progress > /dev/null
cmp built.csv installed.csv || fail "the installed command's CSV differs from the built one's"
echo "installed command: same CSV as the build tree's ($(wc -l < built.csv) detections)"

mkdir elsewhere
mv "$P/share/aerostack/vehicle_detector.model" elsewhere/
if "$P/bin/aerostack" detect clip.avi --gsd 0.3 --tracker off --method detector --out missing.csv --no-progress \
    > /dev/null 2> err.txt; then
  fail "the installed command ran without its model"
fi
[ "$(wc -l < err.txt)" -eq 1 ] && grep -q "^error: .*AEROSTACK_DATA_DIR" err.txt ||
  fail "no one-line error naming AEROSTACK_DATA_DIR: $(cat err.txt)"
AEROSTACK_DATA_DIR=$tmp/elsewhere "$P/bin/aerostack" detect clip.avi --gsd 0.3 --tracker off --method detector \
    --out env.csv --no-progress > /dev/null
cmp built.csv env.csv || fail "the model from AEROSTACK_DATA_DIR gave another CSV"
mv elsewhere/vehicle_detector.model "$P/share/aerostack/"
echo "model: found beside the installed tree, or through AEROSTACK_DATA_DIR ($(cat err.txt))"

launcher=()
[ -n "${CMAKE_CXX_COMPILER_LAUNCHER:-}" ] && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER="$CMAKE_CXX_COMPILER_LAUNCHER")
cmake -S "$src/examples/cpp" -B example -DCMAKE_PREFIX_PATH="$P" -DCMAKE_BUILD_TYPE=Release \
    "${launcher[@]}" > example_configure.log || { cat example_configure.log; fail "configure"; }
cmake --build example -j 2 > example_build.log || { cat example_build.log; fail "build"; }
# Installed with --prefix and moved: the program is told where the model is.
AEROSTACK_DATA_DIR=$P/share/aerostack example/detect_video clip.avi detector > example.txt
awk -F, '{print $1","$3","$4","$5","$6","$7}' built.csv > built_fields.txt
cut -d, -f1-6 example.txt > example_fields.txt
cmp built_fields.txt example_fields.txt || fail "examples/cpp printed other detections"
echo "examples/cpp: built against the installed package, same $(wc -l < example.txt) detections"

if [ -n "$python" ]; then
  init=$(find "$P" -path "*/aerostack/__init__.py" | head -1)
  [ -n "$init" ] || fail "the Python package was not installed"
  PYTHONPATH=$(dirname "$(dirname "$init")") "$python" - "$P" <<'PY'
import sys
import aerostack
assert aerostack.__file__.startswith(sys.argv[1]), aerostack.__file__
aerostack.write_csv("python.csv", list(aerostack.detect("clip.avi", method="detector", gsd=0.3,
                                                      tracker="off")))
PY
  cmp built.csv python.csv || fail "the installed Python module's CSV differs"
  echo "installed Python module ($init): same CSV"
fi
echo "PASS"
