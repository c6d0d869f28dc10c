#!/usr/bin/env bash
# Table-driven checks of bad input through the CLI: each row is a command line, the exit code it
# must give (2: usage or input, 1: run time) and a fragment its one-line message must contain.
# Every row must also leave no output behind. The table of docs/errors.md is generated from
# this table and the messages seen, and must match it (no drift).
# usage: bad_input_test.sh SWITCHDYN_BINARY WORK_DIR [DOCS_FILE]
#   SWITCHDYN_WRITE_DOCS=1 rewrites DOCS_FILE instead of comparing it.
set -u
bin=$1; work=$2; docs=${3:-}
rm -rf "$work"; mkdir -p "$work"
cd "$work" || exit 1
failures=0; passed=0; skipped_h5=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# --- Fixtures: small files, each bad in one way. -------------------------------------------
awk 'BEGIN { print "a_x,a_y,a_z"; for (t = 0; t < 80; t++) printf "%.4f,%.4f,%.4f\n", sin(t*0.2), cos(t*0.2), 0.1*sin(t*0.05) }' > good.csv
awk 'BEGIN { print "a_x,a_y,a_z"; for (t = 0; t < 40; t++) printf "%.4f,%.4f,%.4f\n", sin(t*0.3), cos(t*0.3), 0.1*cos(t*0.05) }' > forty.csv
sed '1s/.*/b_x,b_y,b_z/' good.csv > renamed.csv
cut -d, -f1,2 good.csv > two.csv
printf 'x,y\n1,2\n3\n' > short_row.csv
printf 'x,y\n1,2\n3,4,5\n' > long_row.csv
printf 'x,y\n1,2\n3,abc\n' > word.csv
printf 'x,y\n1,2\n3,inf\n' > inf.csv
printf 'x,y\n1,2\n-Infinity,4\n' > neginf.csv
: > empty.csv
printf '\n  \n\n' > blank.csv
printf 'x,y\n' > header_only.csv
printf '1,2\n3,4\n5,6\n' > no_header.csv
printf 'x,,z\n1,2,3\n' > unnamed.csv
printf 'x,y\n1,2\n\0\1\2,3\n' > binary.csv
printf 'x,y\n1,2\n3,4\n' > tiny.csv
head -3 good.csv > tiny_model.csv
printf 'x,y\n,\nNaN,\n,NaN\n' > all_missing.csv
printf 'x,y\n1,\n2,\n3,\n4,\n' > missing_channel.csv
printf 'x\n1\n2\n3\n' > three_frames.csv
# Finite but extreme values (the supported range: solvers/model/value_range.h).
printf 'a,b\n1e200,1\n2,-1e200\n1,2\n3,4\n5,6\n7,8\n' > spike.csv
awk 'BEGIN { print "a,b"; for (t = 0; t < 40; t++) printf "1e300,%.4f\n", sin(t*0.3) }' > huge_constant.csv
awk 'BEGIN { print "a,b"; for (t = 0; t < 40; t++) printf "%.4fe-200,%.4fe-200\n", sin(t*0.3), cos(t*0.3) }' > tiny_units.csv
awk 'BEGIN { print "a,b"; for (t = 0; t < 40; t++) printf "%.4fe-310,%.4fe-310\n", sin(t*0.3), cos(t*0.3) }' > denormal.csv
awk 'BEGIN { print "a,b"; for (t = 0; t < 40; t++) printf "%.4fe150,%.4fe-150\n", sin(t*0.3), cos(t*0.3) }' > mixed_units.csv
printf 'x,y\n1,2\n' > data.txt
mkdir -p empty_folder same_name
cp good.csv same_name/good.csv
printf '\x93NUMPY\x05\x00\x10\x00{}        ' > bad_version.npy
printf 'not an array' > garbage.npy
printf 'HIERARCHY\nROOT hip\n{\n' > truncated.bvh
printf 'MOTION\n' > no_hierarchy.bvh
head -c 10 good.csv > garbage.c3d
printf '#!OML:ASF\n:units\n  mass 1\n' > walk.amc
printf 'not a skeleton\n' > bad.asf
"$bin" fit --data good.csv --max-rounds 3 --min-rounds 1 --quiet --model m.sdm > fixtures.log 2>&1 || { echo "cannot fit the fixture model"; cat fixtures.log; exit 1; }
head -c 300 m.sdm > truncated.sdm
printf 'garbage\n' > garbage.sdm
sed '1s/ [0-9]*$/ 99/' m.sdm > future.sdm
awk 'NR == 20 { sub(/[0-9]/, "7") } { print }' m.sdm > corrupted.sdm
cmp -s m.sdm corrupted.sdm && { echo "fixture: corrupted.sdm is not corrupted"; exit 1; }
awk 'NR == 11 { $0 = "1e200,0,0" } { print }' good.csv > good_spike.csv
awk -F, 'NR == 1 { print; next } { printf "%se-60,%se-60,%se-60\n", $1, $2, $3 }' good.csv > good_e-60.csv
awk -F, 'NR == 1 { print; next } { printf "%se50,%se50,%se50\n", $1, $2, $3 }' good.csv > good_e50.csv
"$bin" fit --data good_e-60.csv --max-rounds 3 --min-rounds 1 --quiet --model tiny_units.sdm > fixtures.log 2>&1 ||
  { echo "cannot fit the fixture model in units of 1e-60"; cat fixtures.log; exit 1; }
printf 'a file, not a folder\n' > plain_file
awk 'BEGIN { print "label"; for (t = 0; t < 80; t++) print (t < 40 ? "walk" : "run") }' > good_labels.csv
head -80 good_labels.csv > short_labels.csv
awk 'NR == 5 { print "walk,run"; next } { print }' good_labels.csv > two_column_labels.csv
awk 'NR == 1 { print; next } { print "" }' good_labels.csv > unlabelled_labels.csv
awk 'BEGIN { for (t = 0; t < 80; t++) print 3 }' > no_header_labels.csv
mkdir -p labels_dir && cp good_labels.csv labels_dir/good.csv
"$bin" fit --data good.csv --max-rounds 3 --min-rounds 3 --quiet --model m2.sdm --checkpoint ck.txt --checkpoint-every 2 > fixtures.log 2>&1 ||
  { echo "cannot write the fixture checkpoint"; cat fixtures.log; exit 1; }
head -c 1500 ck.txt > truncated_ck.txt
awk 'NR == 6 { sub(/[0-9]/, "5") } { print }' ck.txt > corrupted_ck.txt
cmp -s ck.txt corrupted_ck.txt && { echo "fixture: corrupted_ck.txt is not corrupted"; exit 1; }
sed '1s/ [0-9]*$/ 9/' ck.txt > future_ck.txt

# Keypoint-tracker files, each bad in one way (.h5 ones written with Debian's h5py, below).
dlc_head='scorer,s,s,s\nbodyparts,nose,nose,nose\ncoords,x,y,likelihood\n'
printf "${dlc_head}0,1,2,0.9\n1,3,4,0.9\n" > dlc.csv
printf 'scorer,s,s,s\nbodyparts,nose,nose,nose\ncoordz,x,y,likelihood\n0,1,2,0.9\n' > dlc_no_coords.csv
printf 'scorer,s,s,s\nbodyparts,nose,nose,nose\n' > dlc_two_rows.csv
printf 'scorer,s,s,s\nbodyparts,nose,nose,nose\ncoords,x,y,score\n0,1,2,0.9\n' > dlc_bad_coord.csv
printf 'scorer,s,s,s\nbodyparts,nose,nose\ncoords,x,y,likelihood\n0,1,2,0.9\n' > dlc_short_header.csv
printf "${dlc_head}0,1,2,0.9\n1,3,4\n" > dlc_short_row.csv
printf 'scorer,s,s\nbodyparts,nose,nose\ncoords,x,likelihood\n0,1,0.9\n' > dlc_no_y.csv
printf 'scorer,s,s,s,s\nindividuals,m1,m1,m2,m2\nbodyparts,nose,nose,nose,nose\ncoords,x,y,x,y\n0,1,2,3,4\n1,2,3,4,5\n' > dlc_pair.csv
printf 'a_x,a_y,a_z,a_score,b_x,b_y,b_score,fnum\n1,2,3,0.9,1,2,0.9,0\n' > anipose_no_z.csv
printf 'a_x,a_y,a_z,a_score,fnum\n1,2,3,0.9,0\n1,2,3,0.9,5\n' > anipose_gap.csv
printf 'not a project\n' > flies.slp
printf 'not an HDF5 file\n' > text.h5
mkdir -p twins && cp dlc.csv twins/v1DLC.csv && cp text.h5 twins/v1DLC.h5
hdf5=0
"$bin" --version | grep -q 'HDF5 tracker files: yes' && hdf5=1
if [ "$hdf5" = 1 ]; then
  /usr/bin/python3 - <<'PY' || { echo "cannot write the .h5 fixtures (Debian: python3-h5py; scripts/install_deps.sh)"; exit 1; }
import numpy as np, h5py
def sleap(path, skip=(), nodes=(b"nose", b"tail"), scores_shape=None):
    tracks = np.zeros((1, 2, 2, 4))  # SLEAP's stored order: (tracks, 2, nodes, frames)
    with h5py.File(path, "w") as f:
        if "tracks" not in skip: f["tracks"] = tracks
        if "node_names" not in skip: f["node_names"] = np.array(nodes)
        f["point_scores"] = np.ones(scores_shape or (1, 2, 4))
sleap("sleap_no_names.h5", skip=("node_names",))
sleap("sleap_three_names.h5", nodes=(b"nose", b"tail", b"ear"))
sleap("sleap_scores.h5", scores_shape=(1, 2, 5))
with h5py.File("sleap_3d.h5", "w") as f:
    f["tracks"] = np.zeros((1, 3, 2, 4))
    f["node_names"] = np.array([b"nose", b"tail"])
with h5py.File("neither.h5", "w") as f:
    f["something"] = np.zeros(3)
with h5py.File("dlc_names.h5", "w") as f:  # a pandas table whose names do not match its rows
    g = f.create_group("df_with_missing")
    g.attrs["pandas_type"] = np.bytes_("frame_table")
    t = g.create_dataset("table", data=np.zeros(2, dtype=[("index", "<i8"), ("values_block_0", "<f8", (3,))]))
    t.attrs["values_block_0_kind"] = np.bytes_("(lp0\n(Vs\np1\nVnose\np2\nVx\np3\ntp4\na(g1\ng2\nVy\np5\ntp6\na.")
PY
fi

# --- The table. ------------------------------------------------------------------------------
# case | exit | message fragment | arguments after `switchdyn` (outputs go to bad.sdm, bad_out, bad.csv)
table=$(cat <<'ROWS'
CSV: missing file | 2 | nope.csv: no such file | fit --data nope.csv --model bad.sdm
CSV: empty file | 2 | empty.csv: empty file, expected a header row | fit --data empty.csv --model bad.sdm
CSV: only blank lines | 2 | blank.csv: empty file | fit --data blank.csv --model bad.sdm
CSV: header without rows | 2 | header_only.csv: no data rows after the header | fit --data header_only.csv --model bad.sdm
CSV: no header row | 2 | no_header.csv:1: header: expected column names, found the number '1' | fit --data no_header.csv --model bad.sdm
CSV: unnamed column | 2 | unnamed.csv:1: header: column 2 has no name | fit --data unnamed.csv --model bad.sdm
CSV: row shorter than the header | 2 | short_row.csv:3: expected 2 values (as in the header), found 1 | fit --data short_row.csv --model bad.sdm
CSV: row longer than the header | 2 | long_row.csv:3: expected 2 values (as in the header), found 3 | fit --data long_row.csv --model bad.sdm
CSV: non-numeric cell | 2 | word.csv:3: column 'y': expected a number, found 'abc' | fit --data word.csv --model bad.sdm
CSV: Inf cell | 2 | inf.csv:3: column 'y': value 'inf' is not finite | fit --data inf.csv --model bad.sdm
CSV: -Infinity cell | 2 | neginf.csv:3: column 'x': value '-Infinity' is not finite | fit --data neginf.csv --model bad.sdm
CSV: binary file | 2 | binary.csv: byte 8 is NUL: expected a text CSV file | fit --data binary.csv --model bad.sdm
data: unknown extension | 2 | data.txt: unknown motion file extension '.txt' | fit --data data.txt --model bad.sdm
data: folder without motion files | 2 | empty_folder: folder holds no motion files | fit --data empty_folder --model bad.sdm
data: the same file twice | 2 | --data: good.csv is the same file as good.csv; give each file once | fit --data good.csv good.csv --model bad.sdm
data: the same file by two paths | 2 | --data: ./good.csv is the same file as good.csv | fit --data good.csv ./good.csv --model bad.sdm
data: two outputs of one name | 2 | --data: same_name/good.csv and good.csv are both named 'good', and outputs are written per name | infer --model m.sdm --data good.csv same_name --out bad_out
DeepLabCut: no coords row | 2 | dlc_no_coords.csv:3: DeepLabCut header: expected the row 'coords', found 'coordz' | fit --data dlc_no_coords.csv --fps 30 --model bad.sdm
DeepLabCut: header of two rows | 2 | dlc_two_rows.csv: DeepLabCut header: expected the row 'coords', found the end of the file | fit --data dlc_two_rows.csv --fps 30 --model bad.sdm
DeepLabCut: unknown coordinate | 2 | dlc_bad_coord.csv:3: DeepLabCut header: column 4: expected coords x, y, z or likelihood, found 'score' | fit --data dlc_bad_coord.csv --fps 30 --model bad.sdm
DeepLabCut: header rows of different lengths | 2 | dlc_short_header.csv:2: DeepLabCut header: the row 'bodyparts' has 3 cells, the row 'scorer' 4 | fit --data dlc_short_header.csv --fps 30 --model bad.sdm
DeepLabCut: a body part without y | 2 | dlc_no_y.csv: body part 'nose' has no y column | fit --data dlc_no_y.csv --fps 30 --model bad.sdm
DeepLabCut: row shorter than the header | 2 | dlc_short_row.csv:5: expected 4 values (as in the header rows), found 3 | fit --data dlc_short_row.csv --fps 30 --model bad.sdm
DeepLabCut: no frame rate | 2 | dlc.csv: a DeepLabCut file does not store the video's frame rate; give it with --fps F | fit --data dlc.csv --model bad.sdm
DeepLabCut: unknown individual | 2 | dlc_pair.csv: --individual: no individual named 'm3' (the file has m1, m2) | fit --data dlc_pair.csv --individual m3 --fps 30 --model bad.sdm
DeepLabCut: one-sequence command on two individuals | 2 | dlc_pair.csv: holds 2 individuals (dlc_pair_m1, dlc_pair_m2); choose one with --individual NAME | convert --in dlc_pair.csv --fps 30 --out bad.csv
DeepLabCut: individual of a single-animal file | 2 | dlc.csv: --individual m1: the file holds one unnamed individual | fit --data dlc.csv --individual m1 --fps 30 --model bad.sdm
data options: --individual of a plain CSV | 2 | good.csv: --individual is for multi-animal tracker files | fit --data good.csv --individual m1 --model bad.sdm
data options: negative confidence | 2 | --min-confidence: expected a number in [0, 1e+09], got -1 | fit --data dlc.csv --fps 30 --min-confidence -1 --model bad.sdm
data: a DeepLabCut .h5 beside its .csv | 2 | twins: holds both v1DLC.h5 and v1DLC.csv (DeepLabCut writes one analysis as both) | fit --data twins --fps 30 --model bad.sdm
anipose: a body part without z | 2 | anipose_no_z.csv:1: anipose header: body part 'b' has no z column | fit --data anipose_no_z.csv --fps 30 --model bad.sdm
anipose: frames skipped | 2 | anipose_gap.csv:3: column 'fnum': expected frame 1 after frame 0, found 5 | fit --data anipose_gap.csv --fps 30 --model bad.sdm
SLEAP: a project file | 2 | flies.slp: a SLEAP project file; export an analysis file first | fit --data flies.slp --fps 30 --model bad.sdm
SLEAP: no node_names | 2 | sleap_no_names.h5: no dataset 'node_names' | fit --data sleap_no_names.h5 --fps 30 --model bad.sdm
SLEAP: node names and tracks disagree | 2 | sleap_three_names.h5: dataset 'node_names' has 3 names, but 'tracks' has 2 nodes | fit --data sleap_three_names.h5 --fps 30 --model bad.sdm
SLEAP: point_scores of another shape | 2 | sleap_scores.h5: dataset 'point_scores' has shape (1, 2, 5), expected (1, 2, 4) to match 'tracks' | fit --data sleap_scores.h5 --fps 30 --model bad.sdm
SLEAP: tracks not 2-D points | 2 | sleap_3d.h5: dataset 'tracks' has shape (1, 3, 2, 4), expected (tracks, 2, nodes, frames) | fit --data sleap_3d.h5 --fps 30 --model bad.sdm
HDF5: not an HDF5 file | 2 | text.h5: not an HDF5 file (no HDF5 signature) | fit --data text.h5 --fps 30 --model bad.sdm
HDF5: neither SLEAP nor DeepLabCut | 2 | neither.h5: neither a SLEAP analysis file (no dataset 'tracks') nor a DeepLabCut table | fit --data neither.h5 --fps 30 --model bad.sdm
DeepLabCut .h5: names and values disagree | 2 | dlc_names.h5: 'df_with_missing/table' names 2 columns, but its rows hold 3 values | fit --data dlc_names.h5 --fps 30 --model bad.sdm
NPY: unsupported version | 2 | bad_version.npy: byte 6: expected .npy version 1, 2 or 3 | fit --data bad_version.npy --model bad.sdm
NPY: not an array | 2 | garbage.npy: byte 0: expected the .npy magic | fit --data garbage.npy --model bad.sdm
BVH: truncated hierarchy | 2 | truncated.bvh:3: expected OFFSET, CHANNELS, JOINT, End Site or '}', found the end of the file | fit --data truncated.bvh --model bad.sdm
BVH: no HIERARCHY | 2 | no_hierarchy.bvh:1: expected 'HIERARCHY' | fit --data no_hierarchy.bvh --model bad.sdm
C3D: not a C3D file | 2 | garbage.c3d: byte | fit --data garbage.c3d --model bad.sdm
AMC: no skeleton given | 2 | walk.amc: an .amc motion needs its .asf skeleton | fit --data walk.amc --model bad.sdm
ASF: not a skeleton | 2 | bad.asf:1: expected a section keyword such as :bonedata | fit --data walk.amc --skeleton bad.asf --model bad.sdm
ASF: missing skeleton file | 2 | --skeleton: nope.asf: no such file | fit --data walk.amc --skeleton nope.asf --model bad.sdm
fit: shorter than max(lags)+1 frames | 2 | tiny.csv: 2 frames, but lags up to 2 need at least 3 | fit --data tiny.csv --lags 1,2 --model bad.sdm
fit: every value missing | 2 | all_missing.csv: every value is missing | fit --data all_missing.csv --lags 1 --model bad.sdm
fit: a channel missing in every frame | 2 | channel 'y' is missing in every frame of every sequence | fit --data missing_channel.csv --lags 1 --model bad.sdm
fit: more states than frames | 2 | --states 5 is more than the 3 frames of data | fit --data three_frames.csv --lags 1 --states 5 --model bad.sdm
fit: sequences with different channels | 2 | two.csv: columns differ from those of good.csv | fit --data good.csv two.csv --model bad.sdm
fit: a spike beyond the supported range | 2 | spike.csv: channel 'a', frame 0: value 1e+200 is outside the supported range (magnitude at most 1e+100) | fit --data spike.csv --model bad.sdm
fit: a constant channel beyond the range | 2 | huge_constant.csv: channel 'a', frame 0: value 1e+300 is outside the supported range | fit --data huge_constant.csv --model bad.sdm
fit: channels in units of 1e150 and 1e-150 | 2 | mixed_units.csv: channel 'a', frame 1: value 2.96e+149 is outside the supported range | fit --data mixed_units.csv --model bad.sdm
fit: a channel in units of 1e-200 | 2 | tiny_units.csv: channel 'a' varies by only 7.17e-201 (its sd); supported: an sd of at least 1e-100, or a constant channel | fit --data tiny_units.csv --model bad.sdm
fit: denormal values | 2 | denormal.csv: channel 'a' varies by only 7.17e-311 (its sd) | fit --data denormal.csv --model bad.sdm
infer: a spike against an ordinary model | 2 | good_spike.csv: channel 'a_x', frame 9: value 1e+200 is outside the supported range | infer --model m.sdm --data good_spike.csv --out bad_out
segment: a spike against an ordinary model | 2 | good_spike.csv: channel 'a_x', frame 9: value 1e+200 is outside the supported range | segment --model m.sdm --data good_spike.csv --out bad_out
impute: a spike against an ordinary model | 2 | good_spike.csv: channel 'a_x', frame 9: value 1e+200 is outside the supported range | impute --model m.sdm --data good_spike.csv --out bad_out
forecast: a spike in the held-out frames | 2 | good_spike.csv: channel 'a_x', frame 9: value 1e+200 is outside the supported range | forecast --model m.sdm --data good_spike.csv --out bad_out --holdout 75
infer: data in other units than the model's | 2 | good_e50.csv: channel 'a_y', frame 0: value 1e+50 is 1.74e+110 of the model's training spreads from its training mean, beyond the supported 1e+100; is the data in the units the model was fitted in? | infer --model tiny_units.sdm --data good_e50.csv --out bad_out
fit: lag 0 | 2 | --lags: each lag must be in 1..10000, got 0 | fit --data good.csv --lags 0,1 --model bad.sdm
fit: duplicate lag | 2 | listed twice | fit --data good.csv --lags 1,1 --model bad.sdm
fit: empty lag in the list | 2 | --lags: expected comma-separated positive integers such as 1,2, got '1,,2' | fit --data good.csv --lags 1,,2 --model bad.sdm
fit: lag not a number | 2 | --lags: expected comma-separated positive integers | fit --data good.csv --lags one --model bad.sdm
fit: states not a number | 2 | --states: expected an integer, got 'two' | fit --data good.csv --states two --model bad.sdm
fit: states 0 | 2 | --states: expected an integer in 1..64, got 0 | fit --data good.csv --states 0 --model bad.sdm
fit: states absurd | 2 | --states: expected an integer in 1..64, got 100000 | fit --data good.csv --states 100000 --model bad.sdm
fit: latent 0 | 2 | --latent: expected an integer in 1..256, got 0 | fit --data good.csv --latent 0 --model bad.sdm
fit: latent past the transition's limit | 2 | its dense per-state solves hold; use --latent 23 or less | fit --data good.csv --latent 64 --model bad.sdm
fit: latent past the linear transition's limit | 2 | use --latent 63 or less with this transition and these lags | fit --data good.csv --latent 64 --lags 1 --transition linear --model bad.sdm
fit: fractional integer | 2 | --max-rounds: expected an integer, got '2.5' | fit --data good.csv --max-rounds 2.5 --model bad.sdm
fit: threads 0 | 2 | --threads: expected an integer in 1..256, got 0 | fit --data good.csv --threads 0 --model bad.sdm
fit: min-rounds above max-rounds | 2 | --min-rounds: expected an integer in 1..5, got 10 | fit --data good.csv --max-rounds 5 --min-rounds 10 --model bad.sdm
fit: negative pre-fit rounds | 2 | --advanced prefit-rounds: expected an integer in 0..1000000, got -2 | fit --data good.csv --advanced prefit-rounds=-2 --model bad.sdm
fit: unknown pre-fit | 2 | --advanced prefit: expected none, one-state or linear, got 'two-state' | fit --data good.csv --advanced prefit=two-state --model bad.sdm
fit: negative KL weight | 2 | --advanced kl-weight: expected a number in [1e-09, 1e+06], got -1 | fit --data good.csv --advanced kl-weight=-1 --model bad.sdm
fit: NaN tolerance | 2 | --advanced tolerance: expected a number, got 'nan' | fit --data good.csv --advanced tolerance=nan --model bad.sdm
fit: infinite tolerance | 2 | --advanced tolerance: expected a number, got 'inf' | fit --data good.csv --advanced tolerance=inf --model bad.sdm
fit: negative seed | 2 | --seed: expected an integer in 0.. | fit --data good.csv --seed -1 --model bad.sdm
fit: zero noise floor | 2 | --advanced min-obs-sd: expected a number in [1e-08, 1000], got 0 | fit --data good.csv --advanced min-obs-sd=0 --model bad.sdm
fit: unknown transition | 2 | --transition: expected mlp, gated or linear, got 'foo' | fit --data good.csv --transition foo --model bad.sdm
fit: unknown switching | 2 | --advanced switching: expected recurrent or nonrecurrent, got 'foo' | fit --data good.csv --advanced switching=foo --model bad.sdm
fit: unknown normalisation | 2 | --advanced normalize: expected channel-mean, global, channel or none, got 'foo' | fit --data good.csv --advanced normalize=foo --model bad.sdm
fit: an unknown advanced setting | 2 | --advanced: unknown setting 'foo' | fit --data good.csv --advanced foo=1 --model bad.sdm
fit: an advanced switch given a value | 2 | --advanced sampled-reconstruction: a switch, it takes no value | fit --data good.csv --advanced sampled-reconstruction=1 --model bad.sdm
fit: an advanced setting without its value | 2 | --advanced kl-weight: needs a value, as kl-weight=B | fit --data good.csv --advanced kl-weight --model bad.sdm
fit: an advanced setting given twice | 2 | --advanced kl-weight given twice | fit --data good.csv --advanced kl-weight=1 kl-weight=2 --model bad.sdm
fit: a removed experiment option | 2 | unknown option --strategy | fit --data good.csv --strategy joint --model bad.sdm
fit: --verbose with --quiet | 2 | --verbose and --quiet cannot be given together | fit --data good.csv --verbose --quiet --model bad.sdm
fit: model in a missing folder | 2 | --model: no_dir/bad.sdm: the folder no_dir does not exist | fit --data good.csv --model no_dir/bad.sdm
fit: model path is a folder | 2 | --model: empty_folder is a folder, expected a file name | fit --data good.csv --model empty_folder
fit: history in a missing folder | 2 | --history: no_dir/h.csv: the folder no_dir does not exist | fit --data good.csv --history no_dir/h.csv --model bad.sdm
checkpoint: truncated | 2 | truncated_ck.txt: no checksum line at the end: the checkpoint is truncated | fit --data good.csv --max-rounds 3 --min-rounds 3 --model bad.sdm --resume truncated_ck.txt
checkpoint: corrupted byte | 2 | corrupted_ck.txt: checksum mismatch: the checkpoint is corrupted | fit --data good.csv --max-rounds 3 --min-rounds 3 --model bad.sdm --resume corrupted_ck.txt
checkpoint: future format version | 2 | future_ck.txt:1: checkpoint format version 9 is newer than this switchdyn reads | fit --data good.csv --max-rounds 3 --min-rounds 3 --model bad.sdm --resume future_ck.txt
checkpoint: missing file | 2 | nope.txt: no such checkpoint file | fit --data good.csv --model bad.sdm --resume nope.txt
checkpoint: not a checkpoint | 2 | good.csv:1: not a switchdyn checkpoint | fit --data good.csv --model bad.sdm --resume good.csv
checkpoint: resumed with other options | 2 | --resume: the checkpoint is of another fit: its options are 'max_rounds=3 | fit --data good.csv --max-rounds 3 --min-rounds 3 --advanced kl-weight=0.5 --model bad.sdm --resume ck.txt
checkpoint: resumed with other states | 2 | --resume: the checkpoint is of another fit: it has S=2 K=2 lags {1,2} gated, this fit S=3 | fit --data good.csv --max-rounds 3 --min-rounds 3 --states 3 --model bad.sdm --resume ck.txt
checkpoint: resumed on other data | 2 | --resume: the checkpoint is of another fit: it was fitted on 1 sequences of 80 frames, the data has 1 of 40 | fit --data forty.csv --max-rounds 3 --min-rounds 3 --model bad.sdm --resume ck.txt
checkpoint: --checkpoint-every alone | 2 | --checkpoint-every needs --checkpoint FILE | fit --data good.csv --checkpoint-every 5 --model bad.sdm
checkpoint: --checkpoint-every 0 | 2 | --checkpoint-every: expected an integer in 1..1000000, got 0 | fit --data good.csv --checkpoint bad.csv --checkpoint-every 0 --model bad.sdm
checkpoint: in a missing folder | 2 | --checkpoint: no_dir/ck.txt: the folder no_dir does not exist | fit --data good.csv --checkpoint no_dir/ck.txt --model bad.sdm
options: unknown option | 2 | unknown option --bogus | fit --data good.csv --bogus 1 --model bad.sdm
options: option given twice | 2 | option --states given twice | fit --data good.csv --states 2 --states 3 --model bad.sdm
options: option without its value | 2 | option --states needs a value | fit --data good.csv --model bad.sdm --states
options: stray argument | 2 | unexpected argument 'good.csv' | fit good.csv --model bad.sdm
options: flag given a value | 2 | option --quiet takes no value | fit --data good.csv --quiet=1 --model bad.sdm
options: missing --model | 2 | missing required option --model | fit --data good.csv
options: missing --data | 2 | missing required option --data | fit --model bad.sdm
options: unknown command | 2 | unknown command 'frobnicate' | frobnicate
data options: fps 0 | 2 | --fps: expected a number in [1e-06, 1e+07], got 0 | fit --data good.csv --fps 0 --model bad.sdm
fit: segment duration without a frame rate | 2 | good.csv: --segment-duration is in seconds, but the data has no frame rate (give it with --fps) | fit --data good.csv --segment-duration 1 --model bad.sdm
fit: negative segment duration | 2 | --segment-duration: expected a number in | fit --data good.csv --segment-duration -1 --model bad.sdm
fit: unknown state source | 2 | --advanced states-from: expected data or dynamics, got 'labels' | fit --data good.csv --advanced states-from=labels --model bad.sdm
data options: scale 0 | 2 | --scale: expected a number in [1e-12, 1e+12], got 0 | fit --data good.csv --scale 0 --model bad.sdm
data options: unknown unit | 2 | --unit: expected m, cm, mm or in, found 'parsec' | fit --data good.csv --unit parsec --model bad.sdm
data options: unit of a unitless file | 2 | good.csv: --unit: the file does not say its length unit | fit --data good.csv --unit cm --model bad.sdm
data options: unknown joint | 2 | good.csv: --joints: expected a joint, marker or channel name, found 'knee' | fit --data good.csv --joints knee --model bad.sdm
data options: unknown up axis | 2 | --up-axis: expected x, y or z, got 'w' | fit --data good.csv --up-axis w --model bad.sdm
data options: crop past the end | 2 | good.csv: --first-frame/--last-frame: expected 0 <= first frame <= last frame < 80, found first 500 | fit --data good.csv --first-frame 500 --model bad.sdm
data options: crop reversed | 2 | --last-frame must not be before --first-frame | fit --data good.csv --first-frame 10 --last-frame 5 --model bad.sdm
data options: hide fraction above 0.95 | 2 | --hide: expected a number in [0, 0.95], got 2 | fit --data good.csv --hide 2 --model bad.sdm
data options: hide gaps in seconds without a rate | 2 | good.csv: has no frame rate, so --hide-gap (seconds) cannot be used | fit --data good.csv --hide 0.1 --model bad.sdm
data options: hide gap range reversed | 2 | --hide-gap-frames: the first number must not exceed the second | fit --data good.csv --hide 0.1 --hide-gap-frames 5,2 --model bad.sdm
data options: unknown resampling | 2 | --resample: expected decimate or average, got 'foo' | fit --data good.csv --resample foo --model bad.sdm
model: missing file | 2 | nope.sdm: no such model file | infer --model nope.sdm --data good.csv --out bad_out
model: a folder | 2 | empty_folder: is a folder, expected a model file | infer --model empty_folder --data good.csv --out bad_out
model: not a model | 2 | garbage.sdm:1: not a switchdyn model file | infer --model garbage.sdm --data good.csv --out bad_out
model: truncated | 2 | the file is truncated | infer --model truncated.sdm --data good.csv --out bad_out
model: corrupted byte | 2 | checksum mismatch: the file is corrupted | infer --model corrupted.sdm --data good.csv --out bad_out
model: future format version | 2 | future.sdm:1: model format version 99 is newer than this switchdyn reads | infer --model future.sdm --data good.csv --out bad_out
model: fewer channels than the model | 2 | two.csv: channels do not match the model (2 columns, the model has 3) | infer --model m.sdm --data two.csv --out bad_out
model: joint names differ | 2 | renamed.csv: channels do not match the model (column 1 is 'b_x', the model expects 'a_x') | infer --model m.sdm --data renamed.csv --out bad_out
model: sequence shorter than its lags | 2 | tiny_model.csv: 2 frames, but the model's lags need at least 3 | segment --model m.sdm --data tiny_model.csv --out bad_out
infer: unknown protocol | 2 | --protocol: expected smoothed or filtered, got 'foo' | infer --model m.sdm --data good.csv --out bad_out --protocol foo
infer: unknown predictor | 2 | --predictor: expected corrected, combined, adaptive, residual-carry or latent, got 'foo' | infer --model m.sdm --data good.csv --out bad_out --predictor foo
infer: missing --out | 2 | missing required option --out | infer --model m.sdm --data good.csv
infer: --out is a file | 2 | --out: plain_file exists and is not a folder | infer --model m.sdm --data good.csv --out plain_file
infer: missing data file | 2 | nope.csv: no such file or folder | infer --model m.sdm --data nope.csv --out bad_out
segment: unknown method | 2 | --method: expected marginal or viterbi, got 'foo' | segment --model m.sdm --data good.csv --out bad_out --method foo
segment: minimum duration 0 | 2 | --min-duration: expected an integer in 1..1000000, got 0 | segment --model m.sdm --data good.csv --out bad_out --min-duration 0
segment: --out inside a file | 2 | --out: cannot create the folder plain_file/x | segment --model m.sdm --data good.csv --out plain_file/x
segment: missing labels file | 2 | nope_labels.csv: no such file | segment --model m.sdm --data good.csv --out bad_out --labels nope_labels.csv
segment: labels one short | 2 | short_labels.csv: 79 labels, but sequence good has 80 frames | segment --model m.sdm --data good.csv --out bad_out --labels short_labels.csv
segment: labels row of two columns | 2 | two_column_labels.csv:5: row: expected one column (a label per frame), found 2 | segment --model m.sdm --data good.csv --out bad_out --labels two_column_labels.csv
segment: labels without a header | 2 | no_header_labels.csv:1: header: expected a column name such as 'label', found the number '3' | segment --model m.sdm --data good.csv --out bad_out --labels no_header_labels.csv
segment: no labelled frame | 2 | --labels: unlabelled_labels.csv: no frame is labelled | segment --model m.sdm --data good.csv --out bad_out --labels unlabelled_labels.csv
segment: labels FILE for two sequences | 2 | --labels good_labels.csv is one file, but --data gives 2 sequences | segment --model m.sdm --data good.csv forty.csv --out bad_out --labels good_labels.csv
segment: labels DIR without a sequence's file | 2 | --labels: labels_dir has no forty.csv for sequence forty | segment --model m.sdm --data good.csv forty.csv --out bad_out --labels labels_dir
segment: tolerance in seconds without a frame rate | 2 | the model has no frame rate, so --boundary-tolerance (seconds) cannot be used | segment --model m.sdm --data good.csv --out bad_out --labels good_labels.csv --boundary-tolerance 0.5
segment: tolerance without labels | 2 | --boundary-tolerance scores state changes against labels: give --labels FILE|DIR | segment --model m.sdm --data good.csv --out bad_out --boundary-tolerance-frames 3
generate: state out of range | 2 | --state: expected an integer in -1..1, got 5 | generate --model m.sdm --data good.csv --out bad.csv --state 5
generate: zero steps | 2 | --steps: expected an integer in 1..10000000, got 0 | generate --model m.sdm --data good.csv --out bad.csv --steps 0
generate: two seed sequences | 2 | --data must name one seed sequence, got 2 | generate --model m.sdm --data good.csv forty.csv --out bad.csv
generate: output in a missing folder | 2 | --out: no_dir/bad.csv: the folder no_dir does not exist | generate --model m.sdm --data good.csv --out no_dir/bad.csv
forecast: one sample | 2 | --samples: expected an integer in 2..1000000, got 1 | forecast --model m.sdm --data good.csv --out bad_out --samples 1
forecast: holdout longer than the data | 2 | good.csv: 80 frames, but --holdout 79 with lags up to 2 needs at least 82 | forecast --model m.sdm --data good.csv --out bad_out --holdout 79
forecast: second sequence too short (no partial output) | 2 | forty.csv: 40 frames, but --holdout 50 | forecast --model m.sdm --data good.csv forty.csv --out bad_out --holdout 50
impute: missing model | 2 | nope.sdm: no such model file | impute --model nope.sdm --data good.csv --out bad_out
impute: unknown imputer | 2 | --imputer: expected combined, residual-spline, residual-interpolation or posterior-mean, got 'spline' | impute --model m.sdm --data good.csv --out bad_out --imputer spline
convert: missing input | 2 | nope.csv: no such file | convert --in nope.csv --out bad.csv
convert: --data instead of --in | 2 | convert reads one file: use --in FILE, not --data | convert --data good.csv --out bad.csv
convert: output in a missing folder | 2 | --out: no_dir/bad.csv: the folder no_dir does not exist | convert --in good.csv --out no_dir/bad.csv
demo: too few frames | 2 | --frames: expected an integer in 20..1000000, got 5 | demo --frames 5 --out bad_out
experiment: missing config | 2 | nope.cfg: cannot open the experiment config | experiment --config nope.cfg --out bad.csv
plot: missing infer folder | 2 | nope: no such file or folder | plot all --model m.sdm --infer nope --data good.csv --out bad_out
fit: restarts 0 | 2 | --restarts: expected an integer in 1..1000, got 0 | fit --data good.csv --restarts 0 --model bad.sdm
fit: restarts with a checkpoint | 2 | --restarts cannot be combined with --checkpoint or --resume | fit --data good.csv --restarts 3 --checkpoint bad.csv --model bad.sdm
fit: unknown restart criterion | 2 | --advanced restart-criterion: expected prediction or elbo, got 'best' | fit --data good.csv --restarts 2 --advanced restart-criterion=best --model bad.sdm
fit: unknown stop rule | 2 | --stop: expected elbo or validation, got 'never' | fit --data good.csv --stop never --model bad.sdm
fit: too short to hold out an end | 2 | --stop validation: no training sequence is long enough to hold out its last 15% | fit --data three_frames.csv --stop validation --model bad.sdm
fit: unknown initialisation | 2 | --advanced init: expected pca or random, got 'foo' | fit --data good.csv --advanced init=foo --model bad.sdm
fit: unknown state posterior | 2 | --advanced state-posterior: expected chain or filtered, got 'smoothed' | fit --data good.csv --advanced state-posterior=smoothed --model bad.sdm
infer: unknown state posterior | 2 | --advanced state-posterior: expected chain or filtered, got 'x' | infer --model m.sdm --data good.csv --out bad_out --advanced state-posterior=x
infer: a setting of fit only | 2 | --advanced: unknown setting 'kl-weight' (settings here: state-posterior | infer --model m.sdm --data good.csv --out bad_out --advanced kl-weight=1
select: missing --out | 2 | missing required option --out | select --data good.csv
select: states range reversed | 2 | --states: expected integers in 1..64 such as 1..4 or 2,5,10, got '3..1' | select --data good.csv --states 3..1 --out bad_out
select: a state count twice | 2 | --states: a value is listed twice in '1..3,2' | select --data good.csv --states 1..3,2 --out bad_out
select: latent 0 | 2 | --latent: expected integers in 1..256 such as 1..4 or 2,5,10, got '0' | select --data good.csv --latent 0 --out bad_out
select: bad lag set | 2 | --lags: expected comma-separated positive integers | select --data good.csv --lags 1,2 x --out bad_out
select: --folds with --holdout | 2 | give --folds N or --holdout F, not both | select --data good.csv --folds 3 --holdout 0.2 --out bad_out
select: one fold | 2 | --folds: expected an integer in 2..1000, got 1 | select --data good.csv --folds 1 --out bad_out
select: holdout fraction above 1 | 2 | --holdout: expected a number in [0.01, 0.99], got 1.5 | select --data good.csv --holdout 1.5 --out bad_out
select: blocks too short | 2 | good.csv: --folds 40 (a block) leaves 2 frames, fewer than the 6 a fit or test needs | select --data good.csv --folds 40 --out bad_out
select: unknown criterion | 2 | --criterion: expected predictive, elbo, nrmse or bic, got 'foo' | select --data good.csv --criterion foo --out bad_out
select: --out is a file | 2 | --out: plain_file exists and is not a folder | select --data good.csv --states 1 --folds 2 --max-rounds 2 --min-rounds 1 --out plain_file
compare-states: no inputs | 2 | give --models A.sdm B.sdm with --data, or --infer DIR_A DIR_B | compare-states --out bad.csv
compare-states: one model | 2 | --models: expected two model files, got 1 | compare-states --models m.sdm --data good.csv
compare-states: missing model | 2 | nope.sdm: no such model file | compare-states --models m.sdm nope.sdm --data good.csv
compare-states: --infer with --data | 2 | --infer compares saved posteriors; --data goes with --models | compare-states --infer a b --data good.csv
compare-states: other channels | 2 | two.csv: channels do not match the model | compare-states --models m.sdm m.sdm --data two.csv
ROWS
)

# --- Run each row. ---------------------------------------------------------------------------
generated="$work/errors_table.md"
{
  echo "| case | command | exit | message |"
  echo "|---|---|---|---|"
} > "$generated"
while IFS= read -r row; do
  [ -z "$row" ] && continue
  name=$(echo "$row" | awk -F' [|] ' '{print $1}')
  code=$(echo "$row" | awk -F' [|] ' '{print $2}')
  fragment=$(echo "$row" | awk -F' [|] ' '{print $3}')
  args=$(echo "$row" | awk -F' [|] ' '{print $4}')
  read -r -a argv <<< "$args"
  if [ "$hdf5" = 0 ] && [[ "$args" == *.h5* ]]; then skipped_h5=$((skipped_h5 + 1)); continue; fi
  timeout 120 "$bin" "${argv[@]}" > out.log 2> err.log < /dev/null; rc=$?
  message=$(grep -v '^fit: round\|^infer: round' err.log)
  lines=$(printf '%s\n' "$message" | grep -c .)
  ok=1
  [ "$rc" -eq "$code" ] || { fail "$name: exit $rc, want $code (stderr: $message)"; ok=0; }
  [ "$ok" -eq 1 ] && { grep -qF -- "$fragment" err.log || { fail "$name: message lacks '$fragment' (stderr: $message)"; ok=0; }; }
  [ "$ok" -eq 1 ] && [ "$lines" -ne 1 ] && { fail "$name: expected one message line, found $lines: $message"; ok=0; }
  for leftover in bad.sdm bad_out bad.csv bad.states.csv no_dir plain_file/x; do
    [ -e "$leftover" ] && { fail "$name: left $leftover behind"; rm -rf "$leftover"; ok=0; }
  done
  if find . -name '.switchdyn-partial-*' | grep -q .; then fail "$name: left a partial folder"; find . -name '.switchdyn-partial-*' -exec rm -rf {} +; ok=0; fi
  [ "$ok" -eq 1 ] && passed=$((passed + 1))
  shown=$(printf '%s' "$message" | sed 's/|/\\|/g')
  printf '| %s | `switchdyn %s` | %s | `%s` |\n' "$name" "$args" "$rc" "$shown" >> "$generated"
done <<< "$table"

# --- A failing run keeps the older result. --------------------------------------------------
if "$bin" forecast --model m.sdm --data good.csv --out kept --holdout 10 --samples 5 > /dev/null 2>&1; then
  cp kept/good/forecast.csv kept_before.csv
  "$bin" forecast --model m.sdm --data good.csv forty.csv --out kept --holdout 50 --samples 5 > /dev/null 2>&1
  if cmp -s kept/good/forecast.csv kept_before.csv && [ ! -e kept/forty ]; then passed=$((passed + 1));
  else fail "a failed forecast changed the older results in kept/"; fi
else
  fail "forecast into kept/ failed"
fi
if "$bin" infer --model m.sdm --data good.csv --out inferred --quiet > /dev/null 2>&1 && [ -s inferred/good/prediction.csv ] &&
   [ -s inferred/metrics.json ] && ! find inferred -name '.switchdyn-partial-*' | grep -q .; then passed=$((passed + 1));
else fail "infer did not move its outputs into place"; fi

# --- The documented table must be this one. --------------------------------------------------
if [ "$skipped_h5" -gt 0 ]; then
  echo "built without HDF5: $skipped_h5 .h5 rows skipped, and with them the comparison with $docs"
elif [ -n "$docs" ]; then
  begin='<!-- generated table: begin -->'
  end='<!-- generated table: end -->'
  if [ "${SWITCHDYN_WRITE_DOCS:-0}" = 1 ]; then
    { sed "/^$begin\$/q" "$docs"; cat "$generated"; sed -n "/^$end\$/,\$p" "$docs"; } > "$work/docs.new" && cp "$work/docs.new" "$docs"
    echo "rewrote the table of $docs"
  else
    sed -n "/^$begin\$/,/^$end\$/p" "$docs" | sed '1d;$d' > "$work/docs_table.md"
    if diff -u "$work/docs_table.md" "$generated" > "$work/docs.diff"; then passed=$((passed + 1));
    else fail "$docs is out of date (SWITCHDYN_WRITE_DOCS=1 bash $0 BIN DIR $docs rewrites it):"; head -40 "$work/docs.diff"; fi
  fi
fi

echo "$passed passed, $failures failed"
[ "$failures" -eq 0 ]
