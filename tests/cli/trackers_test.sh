#!/usr/bin/env bash
# Keypoint-tracker files end to end: fit, segment and view on a DeepLabCut CSV (single and
# multi-animal), a DeepLabCut .h5 written by pandas, a SLEAP analysis file written as SLEAP
# writes it (h5py, column-major) and an anipose 3-D CSV, all of one known motion; and that each
# reads back the same values as the plain CSV of that motion (through convert).
# usage: trackers_test.sh SWITCHDYN_BINARY WORK_DIR
# Exit 77 (skip) only for the HDF5 half when the binary was built without HDF5.
set -u
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
bin=$1; work=$2
rm -rf "$work"; mkdir -p "$work"
source "$here/checks.sh"
cd "$work" || exit 1
python=/usr/bin/python3   # Debian's, with python3-h5py and python3-pandas (scripts/install_deps.sh)

# --- One motion, three body parts in 2-D pixels, two regimes (a slow and a fast swing), 240
# frames; frames 50-54 all missing, the tail's likelihood low (0.2) on every 7th frame.
awk 'BEGIN {
  print "frame,nose_x,nose_y,nose_p,ear_x,ear_y,ear_p,tail_x,tail_y,tail_p";
  for (t = 0; t < 240; t++) {
    w = (int(t / 60) % 2) ? 0.35 : 0.12;
    a = sin(w * t); b = cos(w * t);
    nx = 320 + 40 * a; ny = 240 + 25 * b; ex = nx - 12 + 3 * b; ey = ny - 9 + 2 * a; tx = 300 - 35 * a; ty = 250 - 20 * b;
    tp = (t % 7 == 3) ? 0.2 : 0.95;
    if (t >= 50 && t < 55) printf "%d,,,,,,,,,\n", t;
    else printf "%d,%.4f,%.4f,0.99,%.4f,%.4f,0.9,%.4f,%.4f,%.2f\n", t, nx, ny, ex, ey, tx, ty, tp;
  } }' > motion.txt
# DeepLabCut CSV, single animal.
{ echo "scorer,DLC_r50,DLC_r50,DLC_r50,DLC_r50,DLC_r50,DLC_r50,DLC_r50,DLC_r50,DLC_r50"
  echo "bodyparts,nose,nose,nose,ear,ear,ear,tail,tail,tail"
  echo "coords,x,y,likelihood,x,y,likelihood,x,y,likelihood"
  tail -n +2 motion.txt; } > mouseDLC.csv
# The plain CSV the readers must agree with: the tail masked where its likelihood is 0.2.
awk -F, 'NR == 1 { print "nose_x,nose_y,ear_x,ear_y,tail_x,tail_y"; next }
  { tx = $8; ty = $9; if ($10 != "" && $10 + 0 < 0.6) { tx = ""; ty = "" }
    printf "%s,%s,%s,%s,%s,%s\n", $2, $3, $5, $6, tx, ty }' motion.txt > expected.csv
# Multi-animal DeepLabCut CSV: the same motion as m1, and m2 shifted by 100 px.
{ echo "scorer$(printf ',DLC_ma%.0s' $(seq 18))"
  echo "individuals$(printf ',m1%.0s' $(seq 9))$(printf ',m2%.0s' $(seq 9))"
  echo "bodyparts,nose,nose,nose,ear,ear,ear,tail,tail,tail,nose,nose,nose,ear,ear,ear,tail,tail,tail"
  echo "coords$(printf ',x,y,likelihood%.0s' $(seq 6))"
  awk -F, 'NR > 1 { line = $0; for (k = 2; k <= 10; k++) { v = $k; if (v != "" && (k % 3 != 1)) v = v + 100; line = line "," v } print line }' motion.txt
} > pairDLC.csv
# anipose 3-D: z = 0.1 x, the score low where DeepLabCut's tail likelihood was.
awk -F, 'BEGIN { printf "nose_x,nose_y,nose_z,nose_error,nose_ncams,nose_score,tail_x,tail_y,tail_z,tail_error,tail_ncams,tail_score,M_00,center_0,fnum\n" }
  NR > 1 { if ($2 == "") { printf ",,,,0,,,,,,0,,1,0,%d\n", NR - 2; next }
    printf "%s,%s,%.4f,0.5,3,0.9,%s,%s,%.4f,0.7,3,%s,1,0,%d\n", $2, $3, 0.1 * $2, $8, $9, 0.1 * $8, $10, NR - 2 }' motion.txt > session3d.csv

check "reading a DeepLabCut CSV without --fps asks for it" bash -c \
  "! '$bin' convert --in mouseDLC.csv --out x.csv 2> err.txt && grep -q 'mouseDLC.csv: a DeepLabCut file does not store the video.s frame rate; give it with --fps F' err.txt"
check "convert a DeepLabCut CSV" "$bin" convert --in mouseDLC.csv --fps 30 --out mouse_converted.csv
check "convert a plain CSV" "$bin" convert --in expected.csv --fps 30 --out expected_converted.csv
check "the DeepLabCut CSV reads back as the plain CSV of its motion, low likelihood masked" cmp mouse_converted.csv expected_converted.csv
check "convert one individual" "$bin" convert --in pairDLC.csv --individual m2 --fps 30 --out m2.csv
check "m2 is m1 shifted by 100 px" awk -F, 'NR == FNR { a[FNR] = $0; next }
  FNR > 1 { split(a[FNR], e, ","); for (k = 1; k <= 6; k++) if (($k == "") != (e[k] == "") || ($k != "" && ($k - e[k] - 100) ^ 2 > 1e-6)) exit 1 }' \
  expected_converted.csv m2.csv
check "convert an anipose CSV" "$bin" convert --in session3d.csv --fps 30 --out session_converted.csv
check "anipose: body parts only, x/y/z" bash -c "head -1 session_converted.csv | grep -qx 'nose_x,nose_y,nose_z,tail_x,tail_y,tail_z'"

# --- fit, segment, view on each file.
run_format() {  # run_format LABEL FILE NAME [options]: NAME is the sequence the file gives first
  local label=$1 file=$2 name=$3; shift 3
  check "$label: fit" "$bin" fit --data "$file" --fps 30 "$@" --states 2 --latent 2 --lags 1 --max-rounds 3 --min-rounds 1 \
    --seed 0 --quiet --model "$label.sdm"
  check "$label: segment" "$bin" segment --model "$label.sdm" --data "$file" "$@" --out "seg_$label"
  check "$label: a state per frame" test "$(wc -l < "seg_$label/$name/states.csv")" -eq 241
  check "$label: view" "$bin" view --model "$label.sdm" --data "$file" "$@" --states "seg_$label/$name/states.csv" --sequence "$name" \
    --out "$label.html"
  check "$label: the viewer draws it" grep -q '"motions":\[{"label":"observed"' "$label.html"
}
run_format dlc_csv mouseDLC.csv mouseDLC
check "dlc_csv: the viewer draws 2-D points named by body part" grep -q '"joints":\["nose","ear","tail"\],"parents":\[\],"up":1,"planar":true' dlc_csv.html
run_format dlc_multi pairDLC.csv pairDLC_m1
check "dlc_multi: each individual segmented" test -s seg_dlc_multi/pairDLC_m2/states.csv
run_format dlc_pick pairDLC.csv pairDLC_m2 --individual m2
check "dlc_pick: only the individual named" test ! -e seg_dlc_pick/pairDLC_m1
run_format anipose session3d.csv session3d
check "anipose: the viewer draws 3-D points" grep -q '"joints":\["nose","tail"\],"parents":\[\],"up":2,"planar":false' anipose.html

# --- HDF5: a DeepLabCut table written by pandas, a SLEAP analysis file as SLEAP writes it.
if ! "$bin" --version | grep -q 'HDF5 tracker files: yes'; then
  echo "built without HDF5: the .h5 half skipped"
  report_checks || exit 1
  exit 77
fi
if ! "$python" -c 'import h5py, pandas, tables' 2>/dev/null; then
  echo "FAIL: $python cannot import h5py, pandas and tables (Debian: python3-h5py python3-pandas python3-tables; scripts/install_deps.sh)"
  exit 1
fi
check "write the .h5 fixtures" "$python" - <<'PY'
import numpy as np, pandas as pd, h5py
m = pd.read_csv("motion.txt")
values = m.drop(columns=["frame"]).to_numpy(dtype=float)
cols = pd.MultiIndex.from_product([["DLC_r50"], ["nose", "ear", "tail"], ["x", "y", "likelihood"]],
                                  names=["scorer", "bodyparts", "coords"])
# DeepLabCut's own call: to_hdf(..., "df_with_missing", format="table", mode="w")
pd.DataFrame(values, columns=cols).to_hdf("mouseDLC_h5.h5", "df_with_missing", format="table", mode="w")
pd.DataFrame(values, columns=cols).to_hdf("mouseDLC_fixed.h5", "df_with_missing", format="fixed", mode="w")
# SLEAP: tracks (frames, nodes, 2, tracks), point_scores (frames, nodes, tracks), occupancy
# (tracks, frames), each transposed before writing (SLEAP's MATLAB order).
frames = len(m)
xy = values.reshape(frames, 3, 3)[:, :, :2]
scores = values.reshape(frames, 3, 3)[:, :, 2]
tracks = np.stack([xy, xy + 100.0], axis=-1)
point_scores = np.stack([scores, scores], axis=-1)
occupancy = np.ones((2, frames), dtype=np.uint8)
with h5py.File("flies.analysis.h5", "w") as f:
    f["tracks"] = np.transpose(tracks)
    f["point_scores"] = np.transpose(point_scores)
    f["track_occupancy"] = np.transpose(occupancy)
    f["node_names"] = np.array([b"nose", b"ear", b"tail"])
    f["track_names"] = np.array([b"fly0", b"fly1"])
    f["instance_scores"] = np.transpose(np.ones((frames, 2)))
    f["video_path"] = "video.mp4"
PY
check "convert a DeepLabCut .h5 (pandas table)" "$bin" convert --in mouseDLC_h5.h5 --fps 30 --out h5_converted.csv
check "the .h5 table reads back as its CSV" cmp h5_converted.csv expected_converted.csv
check "convert a DeepLabCut .h5 (pandas fixed)" "$bin" convert --in mouseDLC_fixed.h5 --fps 30 --out fixed_converted.csv
check "the fixed-format .h5 reads back as its CSV" cmp fixed_converted.csv expected_converted.csv
check "convert a SLEAP track" "$bin" convert --in flies.analysis.h5 --individual fly0 --min-confidence 0.6 --fps 30 --out fly0.csv
check "SLEAP fly0 with --min-confidence 0.6 reads back as the CSV" cmp fly0.csv expected_converted.csv
run_format dlc_h5 mouseDLC_h5.h5 mouseDLC_h5
run_format sleap flies.analysis.h5 flies.analysis_fly0
check "sleap: each track segmented" test -s seg_sleap/flies.analysis_fly1/states.csv
report_checks
