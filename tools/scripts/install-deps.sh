#!/usr/bin/env bash
# Installs what efgsim needs to build, test and run on Debian 12, as root. Idempotent.
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  libeigen3-dev          # engine: linear algebra
  libtomlplusplus-dev    # scene files (TOML)
  libcli11-dev           # command line
  libfmt-dev             # formatting
  nlohmann-json3-dev     # summary.json
  libgtest-dev           # the test suite
  libbenchmark-dev       # efgsim_bench, efgsim_bench_render (Google Benchmark)
  libegl-dev             # render: EGL/egl.h, eglext.h, libEGL.so (glvnd; --gl egl)
  libgl-dev              # render: GL/glcorearb.h (the GL 3.3 core types and constants)
  libegl-mesa0           # render: Mesa's EGL vendor library, the surfaceless platform
  libgl1-mesa-dri        # render: Mesa's drivers, llvmpipe (swrast) and the GPUs'
  libimgui-dev           # render: Dear ImGui overlay
  libpng-dev             # render: PNG frames
  libturbojpeg0-dev      # view: the live frames as JPEG (libturbojpeg)
  fonts-dejavu-core      # render: the overlay's font
  ffmpeg                 # render: MP4 movies (the ffmpeg command line)
  gnuplot-nox            # study: error/cost charts (the gnuplot command line)
  chromium               # tests: efgsim view in a real browser, headless (tests/browser/)
  python3-websocket      # tests: the DevTools protocol client of that test (and python3)
  parallel               # study: GNU Parallel runs --plan commands (docs/studies.md, smoke)
  clang-format-14        # tests: the C++ layout check (tools/scripts/check-format.sh)
  clang-14               # tests: the sanitizer and fuzzing build (tools/scripts/sanitize-and-fuzz.sh)
  libclang-rt-14-dev     # tests: ASan, UBSan and libFuzzer runtimes for clang 14
)
if [[ $(id -u) -ne 0 ]]; then
  echo "install-deps: run as root (apt-get install)" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${packages[@]}" >/dev/null
# render --gl osmesa (and auto's fallback): opened at run time, not needed to build. Debian's
# Mesa after 25.1 no longer ships it; EGL renders then.
if apt-cache show libosmesa6 >/dev/null 2>&1; then
  apt-get install -y -qq --no-install-recommends libosmesa6 >/dev/null
  echo "install-deps: libosmesa6 present"
else
  echo "install-deps: libosmesa6 is not in this release; efgsim renders with EGL only"
fi
echo "install-deps: ${#packages[@]} packages present"
