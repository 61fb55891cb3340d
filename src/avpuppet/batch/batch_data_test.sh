#!/usr/bin/env bash
# avpuppet batch through the binary on GRID clips of two speakers: every output once, a second
# run that skips all of it, an output removed and redone alone, a video that cannot be decoded
# failing alone (exit 1, the others done, --retry-failed runs it again), Ctrl-C and kill -9 in the
# middle of a run (nothing half-written taken as done; the same command finishes the job), and
# shards that together do every item once.
source "$(dirname "$0")/../cli/cli_test_lib.sh"
require_data grid/multi_speaker
out=$tmp/out
manifest=$tmp/manifest.csv
{
  echo "path,speaker,condition"
  for c in bbaf2n bbal6n bbaz4n; do echo "$data/grid/s1/$c.mpg,s1,clear"; done
  for c in lbax4n lbbc2a; do echo "$data/grid/multi_speaker/$c.mpg,other,noisy"; done
} >"$manifest"

count() { sqlite3 "$out/batch.sqlite" "SELECT count(*) FROM items WHERE $1"; }
if ! command -v sqlite3 >/dev/null; then echo "FAILED: sqlite3 is not installed (scripts/setup)"; exit 1; fi

"$bin" batch "$manifest" -o "$out" --steps track,params --jobs 2 -q
rc=$?
n=$(ls "$out"/track/*.csv "$out"/params/*.csv "$out"/models/*.json 2>/dev/null | wc -l)
[ $rc -eq 0 ] && [ "$n" -eq 12 ] && [ "$(count "state = 'done'")" -eq 12 ] &&
  pass "5 recordings, 2 speakers: 12 items done, 12 outputs" || fail "first run: exit $rc, $n outputs"
grep -Eq "^track +5 +0 +0 " "$out/summary.txt" && grep -Eq "^model +2 +0 +0 " "$out/summary.txt" &&
  pass "summary.txt: $(head -1 "$out/summary.txt")" || fail "summary: $(cat "$out/summary.txt")"
[ "$(sqlite3 "$out/batch.sqlite" "SELECT labels FROM items WHERE id = 'params/lbax4n'")" = "condition=noisy" ] &&
  pass "the label columns are kept" || fail "labels"

head -1 "$out/items.csv" | grep -q "^id,step,speaker,recording,condition,state," &&
  grep -q "^params/lbax4n,params,other,lbax4n,noisy,done,," "$out/items.csv" &&
  pass "items.csv: one row per item, the labels beside" || fail "items.csv: $(head -3 "$out/items.csv")"
# The progress line: on a terminal only.
script -qfec "$bin batch $manifest -o $tmp/tty --steps track" /dev/null >"$tmp/tty.txt"
"$bin" batch "$manifest" -o "$tmp/notty" --steps track >/dev/null 2>"$tmp/notty.err"
grep -q "batch: 5/5 items done, 0 failed, 0 running" "$tmp/tty.txt" && [ ! -s "$tmp/notty.err" ] &&
  pass "a progress line on a terminal, none without" || fail "progress: $(cat -v "$tmp/tty.txt" "$tmp/notty.err")"

before=$(stat -c %Y "$out/params/bbaf2n.csv")
"$bin" batch "$manifest" -o "$out" --steps track,params --jobs 2 >"$tmp/second"
[ $? -eq 0 ] && grep -q "12 done (12 of them before this run)" "$tmp/second" &&
  [ "$(stat -c %Y "$out/params/bbaf2n.csv")" = "$before" ] &&
  pass "the same command again: nothing redone" || fail "second run: $(head -1 "$tmp/second")"

rm "$out/params/bbal6n.csv"
"$bin" batch "$manifest" -o "$out" --steps track,params >"$tmp/third"
grep -q "12 done (11 of them before this run)" "$tmp/third" && [ -s "$out/params/bbal6n.csv" ] &&
  pass "a removed output is made again, alone" || fail "third run: $(head -1 "$tmp/third")"

echo "not a video" >"$tmp/broken.mpg"
cp "$manifest" "$tmp/with_broken.csv"
echo "$tmp/broken.mpg,third,clear" >>"$tmp/with_broken.csv"
"$bin" batch "$tmp/with_broken.csv" -o "$out" --steps track,params >"$tmp/fourth" 2>"$tmp/fourth.err"
rc=$?
[ $rc -eq 1 ] && [ "$(count "state = 'failed'")" -eq 3 ] && [ "$(count "state = 'done'")" -eq 12 ] &&
  grep -q "failed: track/broken: .*broken.mpg" "$tmp/fourth" &&
  grep -q "failed: params/broken: not run: model/third failed" "$tmp/fourth" &&
  pass "a broken video fails alone, with its error (exit 1)" ||
  fail "broken video: exit $rc, $(cat "$tmp/fourth" "$tmp/fourth.err")"
"$bin" batch "$tmp/with_broken.csv" -o "$out" --steps track,params --retry-failed -q
[ "$(sqlite3 "$out/batch.sqlite" "SELECT attempts FROM items WHERE id = 'track/broken'")" -eq 2 ] &&
  pass "--retry-failed runs it again" || fail "--retry-failed"

# Interrupted mid-way: by SIGINT (the batch stops its items and says so), then by kill -9 (its
# items die with it). Avatar videos take long enough to be caught in flight.
run_puppet() {
  "$bin" batch "$manifest" -o "$out" --steps track,params,puppet --jobs 2 \
    --puppet-args "--avatar builtin" -q &
  pid=$!
  for _ in $(seq 100); do
    [ "$(count "step = 'puppet' AND state = 'running'" 2>/dev/null)" -gt 0 ] 2>/dev/null && break
    sleep 0.1
  done
}
run_puppet
kill -INT $pid
wait $pid
rc=$?
[ $rc -eq 130 ] && [ "$(count "state = 'running'")" -eq 0 ] && [ "$(count "step = 'puppet' AND state = 'pending'")" -gt 0 ] &&
  pass "Ctrl-C: exit 130, the items in flight back to pending" ||
  fail "Ctrl-C: exit $rc, $(count "step = 'puppet' AND state = 'pending'") pending"
run_puppet
kill -9 $pid
wait $pid 2>/dev/null
sleep 0.5
leftover=$(pgrep -f "avpuppet puppet .*$out" | wc -l)
[ "$leftover" -eq 0 ] && pass "kill -9: its items die with it" || fail "kill -9: $leftover items still running"
"$bin" batch "$manifest" -o "$out" --steps track,params,puppet --jobs 2 --puppet-args "--avatar builtin" -q
rc=$?
videos=$(ls "$out"/puppet/ | grep -c '\.mp4$')
partial=$(ls -a "$out"/puppet/ | grep -vc '\.mp4$\|^\.\.\?$')
ok=1
for v in "$out"/puppet/*.mp4; do ffprobe -v error "$v" >/dev/null 2>&1 || ok=0; done
[ $rc -eq 0 ] && [ "$videos" -eq 5 ] && [ "$partial" -eq 0 ] && [ $ok -eq 1 ] &&
  pass "the same command finishes: 5 whole videos, no partial file" ||
  fail "after the kill: exit $rc, $videos videos, $partial other files: $(ls -a "$out"/puppet)"

# Shards: together every item once.
for k in 1 2; do
  "$bin" batch "$manifest" -o "$tmp/sharded" --steps track,params --shard $k/2 -q || fail "shard $k"
done
a=$(sqlite3 "$tmp/sharded/shards/1-of-2.sqlite" "SELECT id FROM items")
b=$(sqlite3 "$tmp/sharded/shards/2-of-2.sqlite" "SELECT id FROM items")
all=$(printf '%s\n%s\n' "$a" "$b" | sort)
[ "$(echo "$all" | wc -l)" -eq 12 ] && [ "$(echo "$all" | uniq | wc -l)" -eq 12 ] &&
  [ -n "$a" ] && [ -n "$b" ] && pass "2 shards: 12 items, each once" || fail "shards: $all"
# The Slurm array script: its tasks run as Slurm runs them (SLURM_ARRAY_TASK_ID), one killed
# mid-way and run again, then the merge; and its submission (bash FILE) through a stand-in sbatch
# that records what it was given.
"$bin" batch "$manifest" -o "$tmp/slurm" --steps track,params,puppet --puppet-args "--avatar builtin" \
  --jobs 1 --slurm-script "$tmp/array.sbatch" --slurm-tasks 2 -q
grep -q "^#SBATCH --array=1-2$" "$tmp/array.sbatch" && pass "the array script: 2 tasks" || fail "array script"
SLURM_ARRAY_TASK_ID=1 bash "$tmp/array.sbatch" &
task=$!
for _ in $(seq 100); do
  [ "$(sqlite3 "$tmp/slurm/shards/1-of-2.sqlite" "SELECT count(*) FROM items WHERE step = 'puppet' AND state = 'running'" 2>/dev/null)" -gt 0 ] 2>/dev/null && break
  sleep 0.1
done
kill -TERM $task  # as scancel does
wait $task
for k in 1 2; do SLURM_ARRAY_TASK_ID=$k bash "$tmp/array.sbatch" || fail "task $k"; done
"$bin" batch "$manifest" -o "$tmp/slurm" --steps track,params,puppet --puppet-args "--avatar builtin" \
  --merge-shards 2 >"$tmp/merged"
rc=$?
[ $rc -eq 0 ] && grep -q "^17 items: 17 done" "$tmp/merged" && grep -Eq "^puppet +5 +0 +0 " "$tmp/merged" &&
  [ "$(ls "$tmp/slurm/puppet" | grep -c '\.mp4$')" -eq 5 ] && [ "$(ls "$tmp/slurm/params" | grep -c '\.csv$')" -eq 5 ] &&
  cmp -s "$tmp/merged" "$tmp/slurm/summary.txt" &&
  pass "a task stopped and run again, the merge: every output once, $(head -1 "$tmp/merged")" ||
  fail "slurm merge: exit $rc, $(cat "$tmp/merged")"
mkdir "$tmp/fakebin"
cat >"$tmp/fakebin/sbatch" <<'FAKE'
#!/bin/bash
n=$(ls "$SBATCH_LOG_DIR" | wc -l)
printf '%s\n' "$@" >"$SBATCH_LOG_DIR/$n"
echo "$((100 + n))"
FAKE
chmod +x "$tmp/fakebin/sbatch"
mkdir "$tmp/sbatch_calls"
PATH="$tmp/fakebin:$PATH" SBATCH_LOG_DIR="$tmp/sbatch_calls" bash "$tmp/array.sbatch" >"$tmp/submitted"
grep -q "submitted the array 100 and the merge 101" "$tmp/submitted" &&
  grep -qx -- "--dependency=afterany:100" "$tmp/sbatch_calls/1" &&
  grep -q -- "--merge-shards 2" "$tmp/sbatch_calls/1" &&
  pass "bash FILE submits the array, then the merge after it" ||
  fail "submission: $(cat "$tmp/submitted" "$tmp/sbatch_calls"/*)"

"$bin" batch "$manifest" -o "$tmp/bad" --shard 3/2 2>"$tmp/err"
[ $? -ne 0 ] && grep -q "expected K/N" "$tmp/err" && [ ! -e "$tmp/bad" ] && pass "--shard 3/2 refused" || fail "--shard 3/2"
finish
