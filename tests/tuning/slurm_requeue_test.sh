#!/usr/bin/env bash
# A real one-node Slurm cluster on localhost (munged, slurmctld, slurmd from
# Debian; configuration and state under a temp dir; DESIGN.md "Slurm"), the
# sbatch script `ankletune tune --emit-slurm` writes, a requeue in the
# middle, and the requeued job's result.json against `-j 1`'s.
# Usage: slurm_requeue_test.sh ANKLETUNE
# If the daemons cannot start, the test fails and prints their logs.
set -euo pipefail
bin=$(readlink -f "$1")
tmp=$(mktemp -d /tmp/ankletune_slurm.XXXXXX)
chmod 755 "$tmp"
munge_pid= ctld_pid= slurmd_pid=
export SLURM_CONF=$tmp/slurm.conf

logs() {
  for f in "$tmp"/munged.log "$tmp"/slurmctld.log "$tmp"/slurmd.log "$tmp"/out/slurm-*.out; do
    [ -f "$f" ] && { echo "---- $f"; tail -n 40 "$f"; }
  done
}
fail() { echo "FAIL: $*"; logs; exit 1; }
cleanup() {
  # Daemons stopped by their own pids.
  scontrol shutdown >/dev/null 2>&1 || true
  for p in $slurmd_pid $ctld_pid; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null || true
  done
  [ -n "$munge_pid" ] && kill "$munge_pid" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT

for d in munged slurmctld slurmd sbatch scontrol; do
  command -v "$d" >/dev/null || fail "$d not installed (scripts/setup installs it)"
done

# munge: private key, socket and state, run as the munge user.
mkdir -p "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$tmp/munge"
chmod 755 "$tmp/munge"; chmod 400 "$tmp/munge/munge.key"
runuser -u munge -- setsid munged -F --key-file="$tmp/munge/munge.key" \
  --socket="$tmp/munge/munge.socket" --pid-file="$tmp/munge/munged.pid" \
  --seed-file="$tmp/munge/seed" --log-file="$tmp/munge/munged.log" >"$tmp/munged.log" 2>&1 &
munge_pid=$!
for _ in $(seq 50); do [ -S "$tmp/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$tmp/munge/munge.socket" ] || fail "munged did not start"

port=$((30000 + RANDOM % 20000))
host=$(hostname -s)
mkdir -p "$tmp/state" "$tmp/spool"
cat > "$SLURM_CONF" <<CONF
ClusterName=ankletune
SlurmctldHost=$host
SlurmUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
MpiDefault=pmix
MailProg=/bin/true
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=4 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
setsid slurmctld -D -f "$SLURM_CONF" >>"$tmp/slurmctld.log" 2>&1 &
ctld_pid=$!
setsid slurmd -D -f "$SLURM_CONF" >>"$tmp/slurmd.log" 2>&1 &
slurmd_pid=$!
state=
for _ in $(seq 100); do
  state=$(sinfo -h -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || fail "the node did not become idle (state '$state')"

cat > "$tmp/job.toml" <<'JOB'
source = "synthetic"
evaluations = 60
seeds_per_evaluation = 3
fresh_seeds = 4
[variables.K_d_nm_per_deg]
lower = 5.0
upper = 25.0
start = 10.0
[variables.K]
lower = 0.2
upper = 0.8
start = 0.45
[synthetic]
optimum = [18.0, 0.6]
noise_sd = 0.05
evaluation_delay_s = 0.05
JOB
"$bin" tune "$tmp/job.toml" --out "$tmp/ref" -j 1 -q >/dev/null || fail "the -j 1 reference run failed"
"$bin" tune "$tmp/job.toml" --out "$tmp/out" --emit-slurm --slurm-ntasks 3 --slurm-time 00:10:00 \
  >/dev/null || fail "--emit-slurm failed"
grep -q -- "--requeue" "$tmp/out/tune.sbatch" || fail "no --requeue in the script"
job=$(sbatch --parsable "$tmp/out/tune.sbatch") || fail "sbatch refused the script"

records() { find "$tmp/out/evaluations" -name '*.json' ! -name 'baseline_*' 2>/dev/null | wc -l; }
job_state() { scontrol show job "$job" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'; }
for _ in $(seq 600); do [ "$(records)" -ge 15 ] && break; sleep 0.1; done
[ "$(records)" -ge 15 ] || fail "the job wrote no evaluations (state $(job_state))"
[ "$(job_state)" = RUNNING ] || fail "job not running mid-way (state $(job_state))"
scontrol requeue "$job" || fail "scontrol requeue refused"
before=$(records)
# A requeued job waits for cred_expire unless it is told to start now.
for _ in $(seq 300); do
  s=$(job_state)
  if [ "$s" = PENDING ]; then scontrol update JobId="$job" StartTime=now >/dev/null 2>&1 || true; break; fi
  sleep 0.1
done
for _ in $(seq 1200); do
  s=$(job_state)
  [ "$s" = COMPLETED ] && break
  case "$s" in FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY) fail "job ended $s";; esac
  sleep 0.1
done
[ "$(job_state)" = COMPLETED ] || fail "job did not complete (state $(job_state))"
restarts=$(grep -c "rollouts on 2 MPI worker ranks" "$tmp"/out/slurm-*.out || true)
[ "$restarts" -ge 2 ] || fail "the job was not run twice (requeue) — $restarts starts"
/usr/bin/python3 - "$tmp/ref/result.json" "$tmp/out/result.json" "$tmp/out/resume.json" <<'PY' || fail "result differs"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
# result.json is a function of the job alone; what the checkpoints saved is
# in resume.json beside it.
reused = json.load(open(sys.argv[3]))["runs"][0]["reused_evaluations"]
assert a == b, "requeued result.json differs from -j 1"
assert reused > 0, "the requeued job did not resume from the checkpoints"
print(f"requeued job resumed {reused} evaluations; result.json equals -j 1's")
PY
echo "PASS (requeued after $before evaluations)"
