#!/usr/bin/env bash
# --arkit-csv and --arkit-jsonl of params and puppet on a GRID clip: the Live Link Face CSV's
# columns, order and timecodes, the JSON lines' members, both files' values against the params
# table's --face-state columns (params) and against each other (puppet, batch and streaming),
# and no file at all after an error.
# Usage: cli_arkit_data_test.sh AVPUPPET
source "$(dirname "$0")/cli_test_lib.sh"
require_data grid/s1
clip=$data/grid/s1/bbaf2n.mpg

# check_files CSV JSONL [PARAMS]: the layout, 75 frames at 25 fps, values in range, the two files
# agreeing frame by frame, and with PARAMS (a params table with --face-state) where given.
check_files() {
  python3 - "$@" <<'PY'
import csv, json, math, sys
LLF = ("EyeBlinkLeft EyeLookDownLeft EyeLookInLeft EyeLookOutLeft EyeLookUpLeft EyeSquintLeft "
       "EyeWideLeft EyeBlinkRight EyeLookDownRight EyeLookInRight EyeLookOutRight EyeLookUpRight "
       "EyeSquintRight EyeWideRight JawForward JawRight JawLeft JawOpen MouthClose MouthFunnel "
       "MouthPucker MouthRight MouthLeft MouthSmileLeft MouthSmileRight MouthFrownLeft "
       "MouthFrownRight MouthDimpleLeft MouthDimpleRight MouthStretchLeft MouthStretchRight "
       "MouthRollLower MouthRollUpper MouthShrugLower MouthShrugUpper MouthPressLeft "
       "MouthPressRight MouthLowerDownLeft MouthLowerDownRight MouthUpperUpLeft MouthUpperUpRight "
       "BrowDownLeft BrowDownRight BrowInnerUp BrowOuterUpLeft BrowOuterUpRight CheekPuff "
       "CheekSquintLeft CheekSquintRight NoseSneerLeft NoseSneerRight TongueOut").split()
ANGLES = ("HeadYaw HeadPitch HeadRoll LeftEyeYaw LeftEyePitch LeftEyeRoll RightEyeYaw "
          "RightEyePitch RightEyeRoll").split()
rows = list(csv.reader(open(sys.argv[1])))
header, rows = rows[0], rows[1:]
assert header == ["Timecode", "BlendShapeCount"] + LLF + ANGLES, header
assert len(rows) == 75, len(rows)
lines = [json.loads(l) for l in open(sys.argv[2])]
assert len(lines) == 75, len(lines)
for k, (row, j) in enumerate(zip(rows, lines)):
    assert len(row) == 63, (k, len(row))
    assert row[0] == "00:00:%02d:%02d.000" % (k // 25, k % 25), (k, row[0])
    assert row[1] == "61", row[1]
    values = dict(zip(header[2:], map(float, row[2:])))
    assert all(0 <= values[n] <= 1 for n in LLF), k
    assert j["frame"] == k and abs(j["time"] - k / 25) < 1e-6, j["frame"]
    assert set(j) == {"frame", "time", "face", "blendshapes", "head", "gaze", "tongue"}, set(j)
    assert len(j["blendshapes"]) == 52
    for n in LLF:
        assert abs(j["blendshapes"][n[0].lower() + n[1:]] - values[n]) < 1e-6, (k, n)
    assert abs(j["head"]["yaw"] - values["HeadYaw"]) < 1e-6
    assert abs(j["head"]["pitch"] - values["HeadPitch"]) < 1e-6
    assert set(j["tongue"]) == {"jh", "tb", "td", "ttv", "tth"}
jaw = [float(r[header.index("JawOpen")]) for r in rows]
assert max(jaw) > 0.1, "the jaw never opens: %r" % max(jaw)
if len(sys.argv) > 3:
    table = list(csv.DictReader(open(sys.argv[3])))
    for k, (t, j) in enumerate(zip(table, lines)):
        for name, value in j["blendshapes"].items():
            assert abs(float(t[name]) - value) < 1e-4, (k, name, t[name], value)
        assert j["face"] == (t["success"] == "1")
print("75 frames, 63 columns in Live Link Face's order; JawOpen up to %.2f" % max(jaw))
PY
}

"$bin" params "$clip" -o "$tmp/p.csv" --face-state --landmarks none --save-model "$tmp/s1.json" \
  --arkit-csv "$tmp/p-arkit.csv" --arkit-jsonl "$tmp/p-arkit.jsonl" -q \
  && out=$(check_files "$tmp/p-arkit.csv" "$tmp/p-arkit.jsonl" "$tmp/p.csv" 2>&1) \
  && pass "params --arkit-csv --arkit-jsonl: $out" || fail "params ARKit files: $out"

"$bin" params "$clip" -o "$tmp/ps.csv" --model "$tmp/s1.json" --face-state --landmarks none \
  --arkit-csv "$tmp/ps-arkit.csv" --arkit-jsonl "$tmp/ps-arkit.jsonl" -q \
  && out=$(check_files "$tmp/ps-arkit.csv" "$tmp/ps-arkit.jsonl" "$tmp/ps.csv" 2>&1) \
  && pass "params --model (streaming) --arkit-csv --arkit-jsonl: $out" || fail "params --model ARKit files: $out"

"$bin" puppet "$clip" -o "$tmp/a.mp4" --avatar builtin --size 160x128 \
  --arkit-csv "$tmp/a-arkit.csv" --arkit-jsonl "$tmp/a-arkit.jsonl" -q \
  && out=$(check_files "$tmp/a-arkit.csv" "$tmp/a-arkit.jsonl" 2>&1) \
  && pass "puppet --arkit-csv --arkit-jsonl: $out" || fail "puppet ARKit files: $out"

"$bin" puppet "$clip" -o "$tmp/s.mp4" --model "$tmp/s1.json" --avatar builtin --size 160x128 \
  --arkit-csv "$tmp/s-arkit.csv" --arkit-jsonl "$tmp/s-arkit.jsonl" -q \
  && out=$(check_files "$tmp/s-arkit.csv" "$tmp/s-arkit.jsonl" 2>&1) \
  && pass "puppet --model (streaming) --arkit-csv --arkit-jsonl: $out" || fail "puppet --model ARKit files: $out"

mkdir "$tmp/bad"
expect_error "params --arkit-csv to an unwritable path" "cannot create" \
  "$bin" params "$clip" -o "$tmp/bad/p.csv" --arkit-csv /proc/nope/a.csv -q
expect_error "puppet --arkit-jsonl over its input" "is the input" \
  "$bin" puppet "$clip" -o "$tmp/bad/a.mp4" --arkit-jsonl "$clip" -q
expect_error "puppet with a bad avatar and --arkit-csv" "nope.glb" \
  "$bin" puppet "$clip" -o "$tmp/bad/a.mp4" --avatar "$tmp/nope.glb" --arkit-csv "$tmp/bad/a.csv" -q
[ -z "$(ls -A "$tmp/bad")" ] && pass "no file after the errors" || fail "left: $(ls -A "$tmp/bad")"
finish
