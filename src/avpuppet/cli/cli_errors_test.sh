#!/usr/bin/env bash
# End-to-end checks of the avpuppet binary that need no data: exit codes, one-line errors, no
# output left after a failure. Label unit: runs under the sanitizers too.
# Usage: cli_errors_test.sh AVPUPPET_BINARY
set -u
. "$(dirname "$0")/cli_test_lib.sh"

"$bin" --help >/dev/null && pass "--help" || fail "--help"
"$bin" track --help | grep -q -- "--overlay" && pass "track --help" || fail "track --help"
expect_error "missing input" "no such file: $tmp/nope.mpg" "$bin" track "$tmp/nope.mpg" -o "$tmp/a.csv" -q
echo "not a video" >"$tmp/fake.mp4"
expect_error "unreadable video" "cannot decode video" "$bin" track "$tmp/fake.mp4" -o "$tmp/a.csv" -q
expect_error "--no-prior with --model" "--no-prior is for a model calibrated on the input" "$bin" params "$tmp/fake.mp4" --model "$tmp/m.json" --no-prior -o "$tmp/p.csv" -q
expect_error "train-model with --no-prior and --generic-prior" "--no-prior and --generic-prior contradict" "$bin" train-model "$tmp/fake.mp4" --no-prior --generic-prior "$tmp/p.json" -o "$tmp/m.json" -q
expect_error "train-prior of a missing talker" "$tmp/nobody: no such file or folder" "$bin" train-prior "$tmp/nobody" -o "$tmp/prior.json" -q
expect_error "bad detector" "unknown detector" "$bin" track "$tmp/fake.mp4" -o "$tmp/a.csv" --detector mtcnn -q
expect_error "bad face choice" "unknown face choice" "$bin" track "$tmp/fake.mp4" -o "$tmp/a.csv" --face biggest -q
"$bin" track -o "$tmp/a.csv" >/dev/null 2>&1 && fail "no input accepted" || pass "no input rejected"
# A bare avpuppet prints the commands grouped by what they are for, and exits 0; the shared
# tracking flags are one section of a command's help.
if "$bin" >"$tmp/help.txt" 2>&1; then
  groups=$(grep -c -E '^(The job|Its steps|Training|Perception experiments|Evaluation|Developers. tools)' "$tmp/help.txt")
  [ "$groups" -eq 6 ] && grep -q '^  puppet ' "$tmp/help.txt" && pass "bare avpuppet: grouped help, exit 0" || fail "bare avpuppet help: $(cat "$tmp/help.txt")"
else
  fail "bare avpuppet exits non-zero"
fi
"$bin" params --help | sed -n '/^Face tracking/,/^$/p' | grep -q -- '--redetect-every' && pass "params --help: the tracking flags in their section" || fail "params --help has no tracking section"
"$bin" nosuchcommand >/dev/null 2>&1 && fail "an unknown command accepted" || pass "an unknown command refused"
# A video output is written in the container its name says, or refused before any work.
printf 'frame,jaw1\n0,0\n' >"$tmp/p1.csv"
expect_error "render to .avi" "x.avi: avpuppet writes H.264 video with AAC sound, in MP4, MOV or Matroska" "$bin" render "$tmp/p1.csv" -o "$tmp/x.avi" -q
expect_error "puppet to .webm" "x.webm: avpuppet writes H.264" "$bin" puppet "$tmp/p1.csv" -o "$tmp/x.webm" -q
expect_error "track --overlay to .gif" "o.gif: avpuppet writes H.264" "$bin" track "$tmp/p1.csv" -o "$tmp/t.csv" --overlay "$tmp/o.gif" -q
[ -z "$(ls "$tmp" | grep -E '^(x\.|o\.gif|t\.csv)')" ] && pass "nothing written for a refused video name" || fail "left: $(ls "$tmp")"
[ ! -e "$tmp/a.csv" ] && [ -z "$(ls "$tmp" | grep -E 'a\.csv')" ] && pass "no csv after errors" || fail "csv left after errors"

if command -v ffmpeg >/dev/null; then
  # A clip with no face in it: a test pattern, small because every frame is searched for a face
  # (seconds under the sanitizers at 320x240).
  ffmpeg -loglevel error -f lavfi -i testsrc=size=160x120:rate=25 -t 1 -pix_fmt yuv420p "$tmp/noface.mp4"
  expect_error "no face" "no face found in any of the 25 frames" "$bin" track "$tmp/noface.mp4" -o "$tmp/nf.csv" -q
  [ -z "$(ls "$tmp" | grep nf)" ] && pass "no csv for a faceless video" || fail "faceless video left $(ls "$tmp")"
  expect_error "eval-transfer: no face" "no face" "$bin" eval-transfer "$tmp/noface.mp4" --avatar builtin -o "$tmp/tr_out" -q
  [ ! -e "$tmp/tr_out" ] && [ -z "$(ls "$tmp" | grep tr_out)" ] && pass "eval-transfer: no output folder after an error" || fail "eval-transfer left: $(ls "$tmp")"

  # A signal mid-job leaves nothing behind: SIGTERM (timeout, kill, Slurm) to a job that stops
  # cleanly (render), SIGHUP (a closed terminal) to one that the signal ends (select-frames).
  # Each is signalled once its temporary exists.
  wait_for() {  # PATTERN: until a file in $tmp matches it (20 s at most)
    for _ in $(seq 200); do ls "$tmp" | grep -q -- "$1" && return 0; sleep 0.1; done
    return 1
  }
  awk 'BEGIN { print "frame,timestamp,confidence,success,pose_Tx,pose_Ty,pose_Tz,pose_Rx,pose_Ry,pose_Rz,head_x,head_y,head_scale,jaw1,lips1,lips2,lips3,eyebrow,eyelid_l,eyelid_r,tongue_jh,tongue_tb,tongue_td,tongue_ttv,tongue_tth,fit_error,mouth_interior"
    for (i = 0; i < 3000; i++) printf "%d,%.2f,1,1,0,0,400,0,0,0,80,60,1,%.1f,0,0,0,0,0,0,0,0,0,0,0,0,\n", i, i * 0.04, (i % 10) / 5 - 1 }' >"$tmp/long.csv"
  "$bin" render "$tmp/long.csv" -o "$tmp/sig.mp4" --avatar builtin --size 160x120 -q 2>"$tmp/err_sig" &
  pid=$!
  started=no
  wait_for '^sig\.partial-' && started=yes
  kill -TERM "$pid"
  wait "$pid"
  rc=$?
  [ $started = yes ] && [ $rc -eq 1 ] && grep -qx "avpuppet: error: interrupted; nothing written" "$tmp/err_sig" \
    && [ -z "$(ls "$tmp" | grep '^sig\.')" ] && pass "render: SIGTERM stops it, nothing written (exit $rc)" \
    || fail "render after SIGTERM: started $started, exit $rc, $(cat "$tmp/err_sig"), left $(ls "$tmp" | grep '^sig\.')"
  ffmpeg -loglevel error -f lavfi -i testsrc=size=160x120:rate=25 -t 40 -pix_fmt yuv420p "$tmp/long.mp4"
  "$bin" select-frames "$tmp/long.mp4" -o "$tmp/sel" -q 2>"$tmp/err_hup" &
  pid=$!
  started=no
  wait_for '^sel\.partial-' && started=yes
  kill -HUP "$pid"
  wait "$pid" 2>/dev/null
  rc=$?
  [ $started = yes ] && [ $rc -eq $((128 + 1)) ] && [ -z "$(ls "$tmp" | grep '^sel')" ] \
    && pass "select-frames: SIGHUP ends it, its staging folder removed (exit $rc)" \
    || fail "select-frames after SIGHUP: started $started, exit $rc, $(cat "$tmp/err_hup"), left $(ls "$tmp" | grep '^sel')"
fi

# An output that names an input (or another output) is refused before any work; the input is
# left as it was.
printf 'frame,jaw1\n0,0\n' >"$tmp/in.csv"
before=$(md5sum <"$tmp/in.csv")
expect_error "track over its input" "would destroy the input" "$bin" track "$tmp/in.csv" -o "$tmp/in.csv" -q
expect_error "render over its input" "would destroy the input" "$bin" render "$tmp/in.csv" -o "$tmp/./in.csv" -q
expect_error "params over its input" "would destroy the input" "$bin" params "$tmp/in.csv" -o "$tmp/in.csv" -q
expect_error "puppet --params-out over its input" "--params-out $tmp/in.csv is the input" "$bin" puppet "$tmp/in.csv" -o "$tmp/a.mp4" --params-out "$tmp/in.csv" -q
expect_error "puppet -o and --params-out alike" "both name" "$bin" puppet "$tmp/in.csv" -o "$tmp/a.mp4" --params-out "$tmp/a.mp4" -q
ln -s "$tmp/in.csv" "$tmp/link.csv"
expect_error "params over its input through a link" "would destroy the input" "$bin" params "$tmp/in.csv" -o "$tmp/link.csv" -q
[ "$(md5sum <"$tmp/in.csv")" = "$before" ] && [ ! -e "$tmp/a.mp4" ] && pass "inputs untouched" || fail "an input changed or an output was written"

# eval-transfer: bad arguments fail on one line before any work.
expect_error "eval-transfer: missing clip" "nope.mpg: no such video" "$bin" eval-transfer "$tmp/nope.mpg" -q
expect_error "eval-transfer: renders without a folder" "keep-renders writes into the -o folder" "$bin" eval-transfer "$tmp/nope.mpg" --keep-renders -q
touch "$tmp/clip.mpg"
expect_error "eval-transfer: missing alignment" "clip.align: no alignment for" "$bin" eval-transfer "$tmp/clip.mpg" --align "$tmp" -q
expect_error "eval-transfer: bad closed fraction" "closed fraction must lie between 0 and 1" "$bin" eval-transfer "$tmp/clip.mpg" --closed-fraction 2 --avatar builtin -q

# stimuli: bad lists fail on one line and leave no output folder.
printf 'video,consonant,item\nnope.mp4,b,aba\n' >"$tmp/stim_nocol.csv"
expect_error "stimuli: missing column" "missing column 'vowel'" "$bin" stimuli "$tmp/stim_nocol.csv" -o "$tmp/stim_out" -q
printf 'video,consonant,vowel,item\nnope.mp4,b,a,aba\n' >"$tmp/stim_novideo.csv"
expect_error "stimuli: missing video" "stim_novideo.csv:2: .*nope.mp4: no such file" "$bin" stimuli "$tmp/stim_novideo.csv" -o "$tmp/stim_out" -q
expect_error "stimuli: an audio offset without its unit" "--audio-offset 40: give the unit" "$bin" stimuli "$tmp/stim_novideo.csv" -o "$tmp/stim_out" --audio-offset 40 -q
expect_error "stimuli: a delay without its unit" "--delay jaw1=80: give the unit, e.g. jaw1=80ms" "$bin" stimuli "$tmp/stim_novideo.csv" -o "$tmp/stim_out" --delay jaw1=80 -q
expect_error "stimuli: a bad channel" "--scale: unknown channel 'jaw9'" "$bin" stimuli "$tmp/stim_novideo.csv" -o "$tmp/stim_out" --scale jaw9=0.5 -q
[ ! -e "$tmp/stim_out" ] && [ -z "$(ls "$tmp" | grep 'stim_out')" ] && pass "stimuli: no output after errors" || fail "stimuli left: $(ls "$tmp")"

# live: the camera, the outputs and the model flags.
expect_error "live: a missing camera" "cannot open camera 63: there is no /dev/video63" "$bin" live --camera 63 --csv "$tmp/l.csv" -q
expect_error "live: two inputs" "live: give one input, --camera N or --input FILE" "$bin" live --camera 0 --input "$tmp/clip.mpg" --csv "$tmp/l.csv" -q
expect_error "live: no output" "live: nothing to output; give --window" "$bin" live --input "$tmp/clip.mpg" -q
expect_error "live: --realtime on a camera" "--realtime is for a file" "$bin" live --camera 63 --realtime --csv "$tmp/l.csv" -q
expect_error "live: --save-model with --model" "--save-model saves the model learnt as frames arrive: not with --model" "$bin" live --input "$tmp/clip.mpg" --model "$tmp/m.json" --save-model "$tmp/m2.json" --csv "$tmp/l.csv" -q
expect_error "live: --record to .avi" "r.avi: avpuppet writes H.264" "$bin" live --input "$tmp/clip.mpg" --record "$tmp/r.avi" -q
expect_error "live: --side-by-side alone" "--side-by-side is for --window or --record" "$bin" live --input "$tmp/clip.mpg" --side-by-side --csv "$tmp/l.csv" -q
[ -z "$(ls "$tmp" | grep -E '^l\.csv|^r\.avi|^m2\.json')" ] && pass "live: no output after errors" || fail "live left: $(ls "$tmp")"

finish
