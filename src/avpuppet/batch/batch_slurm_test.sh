#!/usr/bin/env bash
# avpuppet batch on a real Slurm cluster: a single-node cluster (munged, slurmctld, slurmd from
# Debian's slurm-wlm and munge) started here on localhost with a temporary configuration and
# stopped at the end. The batch's job-array script is submitted for GRID clips of two speakers,
# one array task is cancelled mid-way (scancel), the array is submitted again, and then every
# output exists exactly once, nothing half-written, and the merged summary counts every item.
source "$(dirname "$0")/../cli/cli_test_lib.sh"
require_data grid/multi_speaker
for p in munged slurmctld slurmd sbatch squeue scancel sinfo sqlite3; do
  command -v $p >/dev/null || { echo "FAILED: $p is not installed (scripts/setup installs slurm-wlm, munge and sqlite3)"; exit 1; }
done
if [ "$(id -u)" -ne 0 ]; then
  # slurmd starts each job as its user, which only root can do.
  if [ "${AVP_REQUIRE_DATA:-0}" = 1 ]; then echo "FAILED: the Slurm test needs root (slurmd)"; exit 1; fi
  echo "skipping: the Slurm test needs root (slurmd)"
  exit 77
fi

cluster=$tmp/cluster
mkdir -p "$cluster/state" "$cluster/spool"
chmod 700 "$tmp" "$cluster"
stop_cluster() {
  [ -n "${SLURM_CONF:-}" ] && scancel --quiet --user=root 2>/dev/null
  for d in slurmd slurmctld munged; do
    [ -f "$cluster/$d.pid" ] && kill "$(cat "$cluster/$d.pid")" 2>/dev/null
  done
  sleep 0.5
  rm -rf "$tmp"
}
trap stop_cluster EXIT
head -c 1024 /dev/urandom >"$cluster/munge.key"
chmod 400 "$cluster/munge.key"
munged --force --key-file="$cluster/munge.key" --socket="$cluster/munge.sock" \
  --pid-file="$cluster/munged.pid" --log-file="$cluster/munged.log" --seed-file="$cluster/munge.seed" ||
  { echo "FAILED: munged did not start"; exit 1; }
host=$(hostname -s)
port=$((20000 + $$ % 20000))
cat >"$cluster/slurm.conf" <<CONF
ClusterName=avpuppet-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$cluster/munge.sock
CredType=cred/munge
StateSaveLocation=$cluster/state
SlurmdSpoolDir=$cluster/spool
SlurmctldPidFile=$cluster/slurmctld.pid
SlurmdPidFile=$cluster/slurmd.pid
SlurmctldLogFile=$cluster/slurmctld.log
SlurmdLogFile=$cluster/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
KillWait=10
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$cluster/slurm.conf
slurmctld -i && slurmd || { echo "FAILED: the Slurm daemons did not start"; cat "$cluster"/*.log; exit 1; }
for _ in $(seq 100); do sinfo -h -o %t 2>/dev/null | grep -q idle && break; sleep 0.2; done
sinfo -h -o %t | grep -q idle && pass "a single-node Slurm cluster on $host, port $port" ||
  { fail "the node is not idle: $(sinfo 2>&1)"; finish; exit 1; }

# Wait until the queue is empty (at most $1 seconds).
drain() {
  for _ in $(seq $(($1 * 5))); do [ -z "$(squeue -h)" ] && return 0; sleep 0.2; done
  return 1
}
out=$tmp/out
manifest=$tmp/manifest.csv
{
  echo "path,speaker"
  for c in bbaf2n bbal6n bbaz4n; do echo "$data/grid/s1/$c.mpg,s1"; done
  for c in lbax4n lbbc2a; do echo "$data/grid/multi_speaker/$c.mpg,other"; done
} >"$manifest"
"$bin" batch "$manifest" -o "$out" --steps track,params,puppet --puppet-args "--avatar builtin" \
  --jobs 1 --slurm-script "$tmp/array.sbatch" --slurm-tasks 2 -q || fail "the script"
bash "$tmp/array.sbatch" >"$tmp/submitted" || fail "bash array.sbatch: $(cat "$tmp/submitted")"
array=$(sed -n 's/submitted the array \([0-9]*\) .*/\1/p' "$tmp/submitted")
[ -n "$array" ] && pass "submitted: $(cat "$tmp/submitted")" || fail "no array id in: $(cat "$tmp/submitted")"
# Cancel task 1 once it renders an avatar video.
db=$out/shards/1-of-2.sqlite
for _ in $(seq 300); do
  [ "$(sqlite3 "$db" "SELECT count(*) FROM items WHERE step = 'puppet' AND state = 'running'" 2>/dev/null)" -gt 0 ] 2>/dev/null && break
  sleep 0.1
done
scancel "${array}_1"
drain 120 || fail "the first submission did not end"
not_done=$(sqlite3 "$db" "SELECT count(*) FROM items WHERE state != 'done'")
[ "$not_done" -gt 0 ] && pass "task 1 cancelled with $not_done items not done" ||
  fail "task 1 was not caught mid-way"
ls "$out"/logs/slurm/*_1.log >/dev/null 2>&1 && pass "a log per task" || fail "no task logs"

bash "$tmp/array.sbatch" >"$tmp/resubmitted" || fail "resubmitting"
drain 180 || fail "the second submission did not end"
summary=$(head -1 "$out/summary.txt" 2>/dev/null)
[ "$summary" = "$(echo "$summary" | grep '^17 items: 17 done .* 0 failed, 0 not run; 5 recordings')" ] && [ -n "$summary" ] &&
  pass "merged summary: $summary" || fail "merged summary: $(cat "$out/summary.txt" 2>&1) $(cat "$out"/logs/slurm/merge_*.log)"
for step in track:csv:5 params:csv:5 puppet:mp4:5 models:json:2; do
  IFS=: read -r folder ext n <<<"$step"
  have=$(ls "$out/$folder" | grep -c "\.$ext$")
  other=$(ls -A "$out/$folder" | grep -v "\.$ext$" | grep -vc "\.csv\.json$")
  [ "$have" -eq "$n" ] && [ "$other" -eq 0 ] && pass "$folder: $n .$ext, nothing else" ||
    fail "$folder: $have .$ext (want $n), $other other files: $(ls -A "$out/$folder")"
done
ok=1
for v in "$out"/puppet/*.mp4; do ffprobe -v error "$v" >/dev/null 2>&1 || ok=0; done
[ $ok -eq 1 ] && pass "every video reads whole" || fail "a video does not read"
finish
