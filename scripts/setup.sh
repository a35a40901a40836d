#!/usr/bin/env bash
# Installs keylight's build and run dependencies (Debian packages only) and builds it into build/.
# Runs as root with no prompts; safe to run again (apt skips what is installed, the build is
# incremental). KEYLIGHT_BUILD_DIR, KEYLIGHT_BUILD_TYPE and KEYLIGHT_EXTRA_CMAKE_ARGS (e.g.
# -DKEYLIGHT_SANITIZE=ON) change the defaults.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkgconf
  clang-14                                        # offline syntax check of the .cl files
  opencl-c-headers opencl-clhpp-headers ocl-icd-opencl-dev clinfo
  pocl-opencl-icd                                 # OpenCL on the CPU where there is no GPU
  libopencv-dev libglm-dev libcli11-dev nlohmann-json3-dev zlib1g-dev catch2
  libpng-dev                                      # the device bundle's PNG stand-in (scripts/device-bundle)
  libbz2-dev                                      # bzip2-encoded NRRD
  libglfw3-dev libimgui-dev libgl-dev             # keylight view (optional: built if present)
  xvfb xauth libgl1-mesa-dri                      # headless viewer tests
  pybind11-dev python3-dev python3-numpy          # the Python module (optional: built if present)
  python3-pytest python3-matplotlib               # its tests; docs/examples/turntable.py
  python3-vtk9                                    # io_tf_vtk_reference: VTK's own colour maps (52 MB)
  python3                                         # scripts/mutate (standard library only)
  openmpi-bin libopenmpi-dev                      # render --distributed (optional: built if present)
  paraview-dev                                    # its IceT 2.2 headers (libraries: paraview, a dependency)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build_dir=${KEYLIGHT_BUILD_DIR:-build}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${KEYLIGHT_BUILD_TYPE:-Release}" \
  -DKEYLIGHT_TEST_DIRS="io;compare;reference;kernel;image;cli;stress;viewer;bundle;python;package;distributed" \
  -DPython_EXECUTABLE="$(command -v -p python3 || true)" \
  ${KEYLIGHT_EXTRA_CMAKE_ARGS:-}
cmake --build "$build_dir" -j "$(nproc)"
