#!/usr/bin/env bash
# Builds the dataset readers' libFuzzer targets (ASan + UBSan) and runs each for a bounded time.
#   bash fuzz/run_fuzzers.sh [SECONDS_PER_TARGET (default 10)] [TARGET...]
# TARGET: bvh asf_amc c3d npy csv (the default set), or pipeline (fit, infer, segment, impute and
# forecast on decoded data sets: fuzz/pipeline_case.h; builds the whole library with clang).
# Exit: 0 no findings, 1 a finding (crash, sanitizer report, uncaught exception, hang, OOM;
# the input is kept under $FUZZ_DIR/artifacts), 77 clang++ or libFuzzer is missing (CTest skip).
# FUZZ_DIR (default build-fuzz/ in the repository) keeps binaries and corpora between runs.
set -u

seconds="${1:-10}"
shift $(( $# > 0 ? 1 : 0 ))
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(bvh asf_amc c3d npy csv keypoints_csv keypoints_h5)

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
work="${FUZZ_DIR:-$root/build-fuzz}"
shared="${SWITCHDYN_SHARED_DATASETS:-$root/../shared/datasets}"

cxx=""
for candidate in clang++ clang++-18 clang++-17 clang++-16 clang++-15 clang++-14; do
  if command -v "$candidate" >/dev/null 2>&1; then cxx="$candidate"; break; fi
done
if [ -z "$cxx" ]; then echo "run_fuzzers: no clang++ found: skipped"; exit 77; fi

eigen="/usr/include/eigen3"
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I"$root" -I"$eigen")
mkdir -p "$work/bin" "$work/artifacts"

probe="$work/probe.cc"
echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' > "$probe"
if ! "$cxx" "${flags[@]}" "$probe" -o "$work/bin/probe" >/dev/null 2>&1; then
  echo "run_fuzzers: $cxx cannot link -fsanitize=fuzzer (libFuzzer missing; Debian: libclang-rt-14-dev): skipped"
  exit 77
fi

sources_of() {
  case "$1" in
    bvh) echo datasets/bvh.cc datasets/text_scan.cc ;;
    asf_amc) echo datasets/asf_amc.cc datasets/text_scan.cc ;;
    c3d) echo datasets/c3d.cc datasets/text_scan.cc ;;
    npy) echo datasets/npy.cc datasets/text_scan.cc ;;
    csv) echo datasets/csv.cc datasets/text_scan.cc ;;
    keypoints_csv) echo datasets/keypoints.cc datasets/pickle_columns.cc datasets/text_scan.cc ;;
    keypoints_h5) echo datasets/keypoints.cc datasets/keypoint_hdf5.cc datasets/pickle_columns.cc datasets/text_scan.cc ;;
    *) return 1 ;;
  esac
}

# The whole pipeline needs the whole library: a clang build of the project in its own folder
# (-DSWITCHDYN_FUZZ=ON instruments every source), incremental between runs.
build_pipeline() {
  local binary="$work/bin/fuzz_pipeline" tree="$work/pipeline-build"
  echo "run_fuzzers: building fuzz_pipeline (the library, instrumented, in $tree)"
  cmake -S "$root" -B "$tree" -DCMAKE_CXX_COMPILER="$(command -v "$cxx")" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DSWITCHDYN_FUZZ=ON -DSWITCHDYN_BUILD_TESTS=OFF -DSWITCHDYN_PYTHON=OFF > "$work/pipeline-cmake.log" 2>&1 &&
    cmake --build "$tree" --target fuzz_pipeline -j"$(nproc)" > "$work/pipeline-build.log" 2>&1 &&
    cp "$tree/fuzz/fuzz_pipeline" "$binary" ||
    { echo "run_fuzzers: the fuzz_pipeline build failed (logs in $work)"; return 1; }
}

# Compiler and linker flags a target needs beyond the common ones (HDF5 for keypoints_h5).
extra_of() {
  case "$1" in
    keypoints_h5) echo -DSWITCHDYN_HAVE_HDF5 $(pkg-config --cflags --libs hdf5) ;;
  esac
}

# Rebuilds a target when any of its sources or the headers are newer than the binary.
build() {
  [ "$1" = pipeline ] && { build_pipeline; return; }
  local target="$1" binary="$work/bin/fuzz_$1" srcs
  srcs="$(sources_of "$target")" || { echo "run_fuzzers: unknown target '$target'"; return 1; }
  if [ "$target" = keypoints_h5 ] && ! pkg-config --exists hdf5 2>/dev/null; then
    echo "run_fuzzers: fuzz_keypoints_h5: no HDF5 (Debian: libhdf5-dev): not built"
    return 2
  fi
  if [ -x "$binary" ] && [ -z "$(cd "$root" && find fuzz/fuzz_"$target".cc $srcs datasets/*.h -newer "$binary" 2>/dev/null)" ]; then
    return 0
  fi
  echo "run_fuzzers: building fuzz_$target"
  (cd "$root" && "$cxx" "${flags[@]}" "fuzz/fuzz_$target.cc" $srcs $(extra_of "$target") -o "$binary")
}

# The first `frames` frames of a real C3D file, its header's last frame set to match.
c3d_seed() {
  local src="$1" dst="$2" frames=3
  local first points analog block scale_sign word last size
  read_u16() { od -An -tu2 -j"$2" -N2 --endian=little "$1" | tr -d ' '; }
  points="$(read_u16 "$src" 2)"; analog="$(read_u16 "$src" 4)"; first="$(read_u16 "$src" 6)"
  block="$(read_u16 "$src" 16)"; scale_sign="$(od -An -tu1 -j15 -N1 "$src" | tr -d ' ')"
  word=2; [ "$scale_sign" -ge 128 ] && word=4
  last=$(( first + frames - 1 ))
  size=$(( (block - 1) * 512 + frames * (4 * points + analog) * word ))
  head -c "$size" "$src" > "$dst"
  printf "$(printf '\\%03o\\%03o' $(( last & 255 )) $(( last >> 8 )))" | dd of="$dst" bs=1 seek=8 conv=notrunc status=none
}

npy_seed() {
  local dict="{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }"
  while [ $(( (10 + ${#dict} + 1) % 64 )) -ne 0 ]; do dict="$dict "; done
  { printf '\223NUMPY\001\000'; printf "$(printf '\\%03o\\000' $(( ${#dict} + 1 )))"; printf '%s\n' "$dict"
    printf '\000\000\000\000\000\000\360\077\000\000\000\000\000\000\000\100\000\000\000\000\000\000\370\177\000\000\000\000\000\000\020\100'; } > "$1"
}

# Bytes given as decimal numbers, written as they are.
bytes() { local b; for b in "$@"; do printf "$(printf '\\%03o' "$b")"; done; }

# Seeds: the hand-written files in fuzz/seeds, and small pieces of the shared datasets.
seed() {
  local target="$1" corpus="$work/corpus/$1"
  mkdir -p "$corpus"
  case "$target" in
    bvh)
      cp "$root/fuzz/seeds/small_bvh.txt" "$corpus/"
      for f in "$shared"/cmu/*.bvh; do [ -f "$f" ] && head -c 8192 "$f" > "$corpus/head_$(basename "$f")"; done ;;
    asf_amc)
      { cat "$root/fuzz/seeds/small_asf.txt"; printf '\000'; cat "$root/fuzz/seeds/small_amc.txt"; } > "$corpus/small"
      if [ -f "$shared/cmu_amc/35.asf" ]; then
        { cat "$shared/cmu_amc/35.asf"; printf '\000'; head -c 3000 "$shared/cmu_amc/35_01.amc"; } > "$corpus/cmu35"
      fi ;;
    c3d)
      for f in "$shared"/c3d/*.c3d; do [ -f "$f" ] && c3d_seed "$f" "$corpus/$(basename "$f")"; done
      [ -f "$shared/c3d/03_rolling.labels.xml" ] && head -c 2000 "$shared/c3d/03_rolling.labels.xml" > "$corpus/labels.xml" ;;
    npy) npy_seed "$corpus/small.npy" ;;
    pipeline) cp "$root"/fuzz/corpus/pipeline/*.bin "$corpus/" ;;
    csv)
      cp "$root/fuzz/seeds/small_csv.txt" "$corpus/"
      [ -f "$shared/pendulum/test.csv" ] && head -c 2000 "$shared/pendulum/test.csv" > "$corpus/pendulum.csv" ;;
    keypoints_csv)  # first byte: 0 DeepLabCut, 1 anipose, 2 pickle (fuzz_keypoints_csv.cc)
      { bytes 0; cat "$root/fuzz/seeds/small_dlc_csv.txt"; } > "$corpus/dlc"
      { bytes 64; cat "$root/fuzz/seeds/small_dlc_multi_csv.txt"; } > "$corpus/dlc_multi"
      { bytes 1; cat "$root/fuzz/seeds/small_anipose_csv.txt"; } > "$corpus/anipose"
      { bytes 2; printf '(lp0\n(Vs\np1\nVa\np2\nVx\np3\ntp4\na(g1\ng2\nVy\np5\ntp6\na.'; } > "$corpus/pickle" ;;
    keypoints_h5)  # the bytes fuzz_keypoints_h5.cc turns into a SLEAP file and a DeepLabCut table
      bytes 1 31 3 1 2 2 3 $(seq 110 121) 0  2 0 2 97 98 2 99 100 3  2 1 2 3 $(seq 101 106) 0  1 3 1 102 102 102 3  1 1 2 109 49 > "$corpus/sleap"
      { bytes 0 1 0 3 2 0 1; head -c 64 /dev/zero; bytes 1
        printf '(lp0\n(Vs\np1\nVa\np2\nVx\np3\ntp4\na(g1\ng2\nVy\np5\ntp6\na(g1\ng2\nVlikelihood\np7\ntp8\na.'; } > "$corpus/dlc" ;;
  esac
}

status=0
for target in "${targets[@]}"; do
  build "$target"; built=$?
  [ $built -eq 2 ] && continue
  if [ $built -ne 0 ]; then status=1; continue; fi
  seed "$target"
  log="$work/fuzz_$target.log"
  "$work/bin/fuzz_$target" "$work/corpus/$target" -max_total_time="$seconds" -max_len=16384 -timeout="$([ "$target" = pipeline ] && echo 120 || echo 10)" \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$work/artifacts/${target}-" >"$log" 2>&1
  rc=$?
  runs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$')"
  if [ $rc -ne 0 ]; then
    echo "run_fuzzers: fuzz_$target FOUND A PROBLEM (exit $rc); log $log, inputs in $work/artifacts/"
    grep -m5 -E 'ERROR|runtime error|terminate|Assertion' "$log"
    status=1
  else
    echo "run_fuzzers: fuzz_$target ok: ${runs:-?} runs in ${seconds}s, corpus $(ls "$work/corpus/$target" | wc -l) inputs"
  fi
done
exit $status
