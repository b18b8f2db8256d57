#!/usr/bin/env bash
# A sweep on a real one-node Slurm cluster that this script starts on localhost (munged,
# slurmctld, slurmd, all as the current user, every file in one scratch folder, ports free at
# the start) and stops by PID at the end, whatever happens (docs/sweep.md, "Testing on Slurm").
#
#   tests/sweep/slurm_cluster.sh NUDGE SCRATCH
#
# Checks, in order:
#   1. with no controller running, `nudge sweep --slurm` fails with sbatch's reason and reports
#      nothing as submitted;
#   2. the same sweep run locally (--jobs 2) and as a Slurm job array (3 tasks, one of which is
#      made to fail: its journal path is a folder) gives: the failed task reported by --status
#      with its error, no studies.csv; the task resubmitted alone (--resubmit) finishes, the
#      last task gathers, and studies.csv is byte-identical to the local one.
# Needs slurm-wlm and munge (scripts/apt-packages.txt). Exit 0: passed; 77: skipped (no Slurm).
set -euo pipefail
nudge="$(realpath "$1")"
scratch="$(realpath -m "$2")"
for exe in munged mungekey slurmctld slurmd sbatch squeue sinfo scontrol; do
  if ! command -v "$exe" >/dev/null 2>&1 && [ ! -x "/usr/sbin/$exe" ]; then
    echo "SKIP: $exe not installed (slurm-wlm, munge)"
    exit 77
  fi
done
export PATH="$PATH:/usr/sbin"
t_start=$(date +%s)

rm -rf "$scratch"
mkdir -p "$scratch"/{munge,state,spool,log}
chmod 755 "$scratch" "$scratch/munge"  # munged refuses a socket folder that is not o+x
user="$(id -un)"

# Two free TCP ports (bound and released: other tests may be running beside this one).
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')

pids_file="$scratch/pids"
: >"$pids_file"
stop_cluster() {
  # By PID only (read from the daemons' pid files once, before any exits and removes its
  # file), never by name: other clusters may be running.
  local pids=() pid f
  for f in "$scratch/slurmd.pid" "$scratch/slurmctld.pid" "$scratch/munged.pid"; do
    pid="$(cat "$f" 2>/dev/null || true)"
    [ -n "$pid" ] && pids+=("$pid")
  done
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.05; done
    kill -9 "$pid" 2>/dev/null || true
  done
}
on_exit() {
  local rc=$?
  stop_cluster
  if [ $rc -ne 0 ]; then
    echo "--- logs (failure) ---"
    tail -n 30 "$scratch"/log/*.log 2>/dev/null || true
    cat "$scratch"/slurm-run/slurm/*.out 2>/dev/null | tail -n 40 || true
  fi
  echo "slurm test: $(( $(date +%s) - t_start )) s"
  exit $rc
}
trap on_exit EXIT

fail() { echo "FAIL: $*"; exit 1; }

# Wait for a condition, bounded (never a fixed sleep).
wait_for() {  # seconds, then the command
  local limit="$1"; shift
  local end=$(( $(date +%s) + limit ))
  until "$@"; do
    [ "$(date +%s)" -lt "$end" ] || return 1
    sleep 0.2
  done
}

cat >"$scratch/slurm.conf" <<EOF
ClusterName=nudgetest
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$scratch/munge/munge.socket
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$scratch/log/slurmctld.log
SlurmdLogFile=$scratch/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
ReturnToService=2
MailProg=/bin/true
MpiDefault=none
# sbatch gives up on an unreachable controller after about this (default 10 s; check 1 waits for it)
MessageTimeout=3
NodeName=localhost CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$scratch/slurm.conf"

spec="$scratch/spec.yaml"
cat >"$spec" <<'EOF'
name: slurm-test
study: {subjects: 3, repetitions: 1}
factors:
  control.shared_task: [approach_axis, approach_line]
replicates: 3
seed: 5
EOF

# 1. No controller: a clear error, nothing submitted. (munged is not running either.)
set +e
out="$("$nudge" sweep "$spec" --out "$scratch/nocluster" --slurm --tasks 2 2>&1)"
rc=$?
set -e
echo "$out"
[ $rc -ne 0 ] || fail "--slurm without a controller exited 0"
grep -q "sbatch could not submit" <<<"$out" || fail "no sbatch error in: $out"
grep -q "submitted Slurm job" <<<"$out" && fail "reported a submission"
[ ! -f "$scratch/nocluster/slurm/jobs.json" ] || fail "a job was recorded"

# The local reference run.
"$nudge" sweep "$spec" --out "$scratch/local" --jobs 2 --no-report --no-progress >/dev/null

# 2. Start the cluster.
mungekey --create --keyfile="$scratch/munge.key" --force >/dev/null 2>&1 ||
  dd if=/dev/urandom of="$scratch/munge.key" bs=1024 count=1 status=none
chmod 600 "$scratch/munge.key"
munged --key-file="$scratch/munge.key" --socket="$scratch/munge/munge.socket" --pid-file="$scratch/munged.pid" \
  --log-file="$scratch/log/munged.log" --seed-file="$scratch/munged.seed" --force
slurmctld -f "$scratch/slurm.conf" -i
slurmd -f "$scratch/slurm.conf"
wait_for 30 bash -c '[ "$(sinfo -h -o %T 2>/dev/null)" = idle ]' || fail "the node did not become idle"
echo "cluster up after $(( $(date +%s) - t_start )) s (ports $ctld_port, $slurmd_port)"

# Submit held, so the failure can be set up before any task starts: task 1's journal path is
# a folder, which its task cannot open (a real failure, no test hook in nudge).
run="$scratch/slurm-run"
out="$("$nudge" sweep "$spec" --out "$run" --slurm --tasks 3 --sbatch-arg=--hold)"
echo "$out"
job="$(sed -n 's/^submitted Slurm job \([0-9]*\).*/\1/p' <<<"$out")"
[ -n "$job" ] || fail "no job id in: $out"
mkdir "$run/shards/shard_1.csv"
scontrol release "$job"

wait_for 60 test -f "$run/shards/shard_1.failed" || fail "task 1 did not fail"
wait_for 60 bash -c "[ -f '$run/shards/shard_0.done' ] && [ -f '$run/shards/shard_2.done' ]" ||
  fail "tasks 0 and 2 did not finish"
[ ! -f "$run/studies.csv" ] || fail "studies.csv written with a task missing"
set +e
status="$("$nudge" sweep --status "$run")"
rc=$?
set -e
echo "$status"
[ $rc -eq 3 ] || fail "--status of an incomplete sweep exited $rc, not 3"
grep -q "task 1: FAILED" <<<"$status" || fail "--status does not report task 1 as failed"
grep -q -- "--resubmit" <<<"$status" || fail "--status does not say how to resubmit"
set +e
"$nudge" sweep --merge "$run" >/dev/null 2>&1
rc=$?
set -e
[ $rc -ne 0 ] || fail "--merge of an incomplete sweep succeeded"
[ ! -f "$run/studies.csv" ] || fail "--merge wrote studies.csv with a task missing"

# Repair and resubmit that task alone; it is the last one, so it gathers.
rmdir "$run/shards/shard_1.csv"
out="$("$nudge" sweep --resubmit "$run")"
echo "$out"
grep -q "array 1$" <<<"$out" || fail "resubmitted more than task 1: $out"
wait_for 60 test -f "$run/studies.csv" || fail "no studies.csv after the resubmitted task"
"$nudge" sweep --status "$run" || fail "--status after the merge"
cmp "$scratch/local/studies.csv" "$run/studies.csv" || fail "studies.csv differs between local and Slurm"
echo "PASS: Slurm and local studies.csv are byte-identical ($(($(wc -l <"$run/studies.csv") - 1)) studies)"
