#!/usr/bin/env bash
# Installs dependencies, builds, and runs the whole test suite with CTest; then builds again
# with AddressSanitizer + UndefinedBehaviorSanitizer into build-asan/ (with clang: also the
# whole-pipeline libFuzzer target, whose bounded run is one of its tests) and runs the suite
# there, less its slowest tests (the readers' bounded fuzz run, the browser test, the
# installed-package consumer, the real-data grid, the SIGTERM and SIGKILL resume tests, the
# mpirun test (Open MPI's own allocations, never freed, would be leak reports; the sharing of the
# rounds is tested there by distributed_test, with threads as ranks), the long real recording's
# forecast (an accuracy bound on 1,480 frames of markers, two minutes under the sanitizers; its
# code runs in the pipeline tests), and the seeded pipeline cases, which fuzz_pipeline covers here: none of them would tell the
# sanitizers more than the rest of the suite does, and CI has 40 minutes). SWITCHDYN_SKIP_SANITIZE=1
# skips the second build.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install_deps.sh"
bash "$root/scripts/build.sh"
cd "$root/build"
ctest --output-on-failure -j "$(nproc)" --timeout 900

if [ "${SWITCHDYN_SKIP_SANITIZE:-0}" != 1 ]; then
  asan=$root/build-asan
  # With clang (installed for the fuzz targets) this build is also the instrumented one of the
  # whole-pipeline libFuzzer target, whose bounded run is a test of this suite (fuzz_pipeline).
  clang=$(command -v clang++-14 || command -v clang++ || true)
  compiler=(-DSWITCHDYN_SANITIZE=ON)
  [ -n "$clang" ] && compiler=(-DCMAKE_CXX_COMPILER="$clang" -DSWITCHDYN_FUZZ=ON)
  cmake -S "$root" -B "$asan" -DCMAKE_BUILD_TYPE=RelWithDebInfo "${compiler[@]}" >/dev/null
  cmake --build "$asan" -j "$(nproc)"
  cd "$asan"
  # Bounds that hold on gcc's floating-point path (the release run checks them) but not on
  # clang's: these fits reach another optimum from the same seed under clang (the state layer on
  # simulated switching-linear data 0.92 and 0.84 against >= 0.95), so here they would test
  # the compiler, not the memory.
  seed_bound_tests='Segments\.ChainPosteriorRecoversTheSwitchingLinearRegimes|ModelSelection\.TransitionPriorKeepsTheThreeStateFitOnAHeldOutBlock|StateLayer\.RecoversTheRegimesOfSwitchingLinearData|StateLayer\.ASegmentDurationMakesTheStatesStickier'
  [ -n "$clang" ] || seed_bound_tests='-'

  # Any report fails the test that triggered it (UBSan does not recover: -fno-sanitize-recover).
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export LSAN_OPTIONS=suppressions=$root/scripts/lsan.supp:print_suppressions=0
  ctest --output-on-failure -j "$(nproc)" --timeout 1800 \
        -E "^(fuzz_readers|viz_cli_and_browser|installed_package_consumer|cli_real_data_grid|cli_hard_kill|cli_kill_and_resume|cli_mpi|PipelineProperty\.SeededRandomInputs|LongRecording\..*|$seed_bound_tests)\$"
fi
