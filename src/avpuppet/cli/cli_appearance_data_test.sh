#!/usr/bin/env bash
# End-to-end checks of the avpuppet binary on real clips (../shared/data): eyelids and tongue
# (select-frames, train-appearance, params/puppet --appearance).
# Usage: cli_appearance_data_test.sh AVPUPPET_BINARY
set -u
. "$(dirname "$0")/cli_test_lib.sh"
require_data grid/s1
clip=$data/grid/s1/bbaf2n.mpg
# A speaker model and one landmark table, as cli_track_data_test.sh makes them.
mkdir "$tmp/tracks"
"$bin" track "$clip" -o "$tmp/tracks/bbaf2n.csv" -q || fail "track $clip"
clips5=()
for id in bbaf2n bbal6n bbaz4n bbbm1s bbbs5s; do clips5+=("$data/grid/s1/$id.mpg"); done
"$bin" train-model "${clips5[@]}" -o "$tmp/s1.json" --speaker "GRID s1" -q >/dev/null || fail "train-model on 5 clips"
if "$bin" select-frames "${clips5[@]}" -o "$tmp/sel" -q >"$tmp/select.txt"; then
  n=$(ls "$tmp/sel/crops" | wc -l)
  [ -s "$tmp/sel/selection.json" ] && [ -s "$tmp/sel/annotations.json" ] && [ -s "$tmp/sel/contact_sheet.png" ] \
    && [ "$n" -ge 24 ] && pass "select-frames: $n crops, selection, annotations, contact sheet" || fail "select-frames output: $(ls "$tmp/sel")"
else
  fail "select-frames"
fi
expect_error "select-frames into a used folder" "already exists and is not empty" "$bin" select-frames "$clip" -o "$tmp/sel" -q
if "$bin" train-appearance "$tmp/sel" -o "$tmp/look.json" >"$tmp/train.txt"; then
  grep -q "eyelid      R^2" "$tmp/train.txt" && grep -q "the tongue follows the jaw" "$tmp/train.txt" \
    && pass "train-appearance: eyelid map, no tongue labels" || fail "train-appearance report: $(cat "$tmp/train.txt")"
else
  fail "train-appearance"
fi
"$bin" params "$clip" -o "$tmp/ap.csv" --appearance "$tmp/look.json" --landmarks none 2>"$tmp/ap.err" \
  && grep -q "eyelids from the eye appearance map, tongue follows the jaw only" "$tmp/ap.err" \
  && [ "$(awk -F, 'NR > 1 && $20 != "" && $21 != ""' "$tmp/ap.csv" | wc -l)" -eq 75 ] \
  && pass "params --appearance: eyelids on all 75 frames" || fail "params --appearance: $(cat "$tmp/ap.err")"
"$bin" params "$clip" -o "$tmp/lm.csv" 2>"$tmp/lm.err" && grep -q "eyelids from the lid landmarks.*(no appearance model)" "$tmp/lm.err" \
  && pass "params says where eyelids come from without --appearance" || fail "params header line: $(cat "$tmp/lm.err")"
"$bin" puppet "$clip" --model "$tmp/s1.json" --appearance "$tmp/look.json" -o "$tmp/ap.mp4" -q \
  && [ -s "$tmp/ap.mp4" ] && pass "puppet --appearance" || fail "puppet --appearance"
ffmpeg -loglevel error -i "$clip" -vf scale=180:144 "$tmp/small.mp4"
"$bin" params "$tmp/small.mp4" -o "$tmp/small.csv" --appearance "$tmp/look.json" -q 2>"$tmp/small.err" \
  && grep -q "75 frames unreadable (first: eye_l: too small" "$tmp/small.err" \
  && [ "$(awk -F, 'NR > 1 && $5 == 1 && $20 == ""' "$tmp/small.csv" | wc -l)" -eq 75 ] \
  && pass "faces too small for the eye crops: empty eyelid cells and a notice" || fail "small faces: $(cat "$tmp/small.err")"
expect_error "params --appearance on a landmark table" "--appearance reads the pixels" "$bin" params "$tmp/tracks/bbaf2n.csv" --model "$tmp/s1.json" --appearance "$tmp/look.json" -o "$tmp/e.csv" -q
expect_error "params with an articulatory model as --appearance" "not an avpuppet-appearance-model file" "$bin" params "$clip" --appearance "$tmp/s1.json" -o "$tmp/e.csv" -q
expect_error "train-appearance without a selection" "selection.json: cannot open" "$bin" train-appearance "$tmp" -o "$tmp/m.json"
cp -r "$tmp/sel" "$tmp/sel2"
sed -i 's/"selection": "[0-9a-f]*"/"selection": "0123456789abcdef"/' "$tmp/sel2/annotations.json"
expect_error "annotations of another selection" "belongs to another selection" "$bin" train-appearance "$tmp/sel2" -o "$tmp/m.json"
cp "$tmp/sel/annotations.json" "$tmp/sel2/annotations.json"
sed -i 's/"eye_l-001"/"eye_l-999"/' "$tmp/sel2/annotations.json"
expect_error "annotation of an unknown item" "eye_l-999, which is not in the selection" "$bin" train-appearance "$tmp/sel2" -o "$tmp/m.json"
[ -z "$(ls "$tmp" | grep -E '^e\.csv$|^m\.json$|partial')" ] && pass "no output after appearance errors" || fail "left: $(ls "$tmp")"

finish
