#!/usr/bin/env bash
# The second half of the README's test command (CI): the whole test suite again, built with
# clang, AddressSanitizer and UBSan (-fno-sanitize-recover=all) and with asserts on (Eigen's
# index checks), then a minute of libFuzzer shared by the six targets (tools/scripts/fuzz.sh: the
# scene loader, the view's HTTP request parser, the inspect commands, checkpoints, the study's
# strings and files, the PNG reader), each from its committed seeds. Any sanitizer report,
# assert or fuzzer finding fails it. docs/reliability.md, docs/view.md.
set -euo pipefail
cd "$(dirname "$0")/../.."
# Debug for the asserts, at -O2: at -O1 (and with the engine instrumented for the fuzzer) a
# physics test took 176 s against 49 s at -O2 (9 s in Release), and the suite 8 min 48 s.
cmake -S . -B build-asan -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-O2 -gline-tables-only" -DEFGSIM_SANITIZE=ON -DEFGSIM_FUZZ=ON >/dev/null
# What the tests run, not the studies and benchmarks.
cmake --build build-asan -j2 --target efgsim efgsim_tests efgsim_bad_scenes_test \
  efgsim_scene_fuzzer efgsim_http_fuzzer efgsim_inspect_fuzzer efgsim_checkpoint_fuzzer \
  efgsim_study_fuzzer efgsim_png_fuzzer
# Without the six `long` physics tests (tests/CMakeLists.txt says why): about 37 s less.
ctest --test-dir build-asan --output-on-failure -j2 -LE long
bash tools/scripts/fuzz.sh "${EFGSIM_FUZZ_SECONDS:-60}"
