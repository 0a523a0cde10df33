#!/usr/bin/env bash
# A real SLURM run of a sweep on this machine, and the same with GNU parallel: as root on
# Debian, install slurm-wlm, munge and parallel (if missing), start a single-node cluster
# (munged, slurmctld, slurmd) with its configuration and state in a private folder, submit
# the README's array job (docs/cluster.md: every task `lanegame sweep ... --shard
# "$SLURM_ARRAY_TASK_ID/N"` into one shared folder), wait for it, merge with `report`, and
# check that the records and the report equal a single-machine `sweep` of the same grid
# (apart from timing). Then the same shards under GNU parallel. Stops the cluster on exit.
#
#   sudo scripts/cluster/slurm_local.sh [OUT]     (default OUT: out/cluster; TASKS=2 SEEDS=2)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
out="$(realpath -m "${1:-out/cluster}")"
tasks="${TASKS:-2}"
seeds="${SEEDS:-2}"
[ "$(id -u)" = 0 ] || { echo "slurm_local: run as root (it installs packages and starts daemons)" >&2; exit 1; }
if ! command -v sbatch >/dev/null || ! command -v munged >/dev/null || ! command -v parallel >/dev/null; then
  echo "slurm_local: installing slurm-wlm, munge and parallel (Debian)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge parallel >/dev/null
fi
[ -x target/release/lanegame ] || cargo build --release --quiet
lanegame="$root/target/release/lanegame"
rm -rf "$out"
mkdir -p "$out"
etc="$out/slurm"
mkdir -p "$etc/state" "$etc/spool" "$etc/munge"
host="$(hostname -s)"

# munge: its own key and socket in the private folder.
dd if=/dev/urandom of="$etc/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$etc/munge/munge.key"
socket="$etc/munge/munge.socket"
munged --force --key-file="$etc/munge/munge.key" --socket="$socket" --pid-file="$etc/munge/munged.pid" \
  --log-file="$etc/munge/munged.log" --seed-file="$etc/munge/munge.seed"
cat >"$etc/slurm.conf" <<CONF
ClusterName=lanegame
SlurmctldHost=$host
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
SlurmUser=root
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
StateSaveLocation=$etc/state
SlurmdSpoolDir=$etc/spool
SlurmctldPidFile=$etc/slurmctld.pid
SlurmdPidFile=$etc/slurmd.pid
SlurmctldLogFile=$etc/slurmctld.log
SlurmdLogFile=$etc/slurmd.log
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=main Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$etc/slurm.conf"
stop() {
  for p in slurmd slurmctld; do [ -f "$etc/$p.pid" ] && kill "$(cat "$etc/$p.pid")" 2>/dev/null || true; done
  [ -f "$etc/munge/munged.pid" ] && kill "$(cat "$etc/munge/munged.pid")" 2>/dev/null || true
}
trap stop EXIT
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 60); do sinfo -h -o %t 2>/dev/null | grep -qx idle && break; sleep 1; done
sinfo -h -o "%P %D %t %c" | sed 's/^/slurm_local: partition /'
sinfo -h -o %t | grep -qx idle || { echo "slurm_local: the node did not come up (logs in $etc)" >&2; exit 1; }

grid=(--scenario sumo_nets/scenarios/flow.toml --grid flow.density_veh_h_lane=800,1600 --seeds "$seeds")
# The README's array job (docs/cluster.md), with TASKS tasks and the grid above.
cat >"$out/job.sh" <<JOB
#!/bin/bash
#SBATCH --array=1-$tasks --cpus-per-task=1 --output=$out/job-%a.log
cd $root
$lanegame sweep ${grid[*]} \\
  --jobs 1 --shard "\${SLURM_ARRAY_TASK_ID}/$tasks" --out $out/slurm-sweep
JOB
job="$(sbatch --parsable "$out/job.sh")"
echo "slurm_local: submitted array job $job ($tasks tasks)"
for _ in $(seq 1800); do [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break; sleep 1; done
[ -z "$(squeue -h -j "$job")" ] || { echo "slurm_local: job $job still queued after 30 min" >&2; exit 1; }
for t in $(seq "$tasks"); do grep -h "runs done" "$out/job-$t.log" | sed "s/^/slurm_local: array task $t: /"; done
"$lanegame" report "$out/slurm-sweep/runs" --out "$out/slurm-report" >/dev/null

# GNU parallel: the same shards as separate processes into one folder.
parallel --will-cite -j "$tasks" "$lanegame" sweep "${grid[@]}" --jobs 1 --shard {}/"$tasks" --out "$out/parallel-sweep" \
  ::: $(seq "$tasks") >"$out/parallel.log" 2>&1
echo "slurm_local: GNU parallel: $(grep -c "runs done" "$out/parallel.log") shards done"
"$lanegame" report "$out/parallel-sweep/runs" --out "$out/parallel-report" >/dev/null

# One machine, one command.
"$lanegame" sweep "${grid[@]}" --jobs 2 --out "$out/single-sweep" >"$out/single.log" 2>&1
"$lanegame" report "$out/single-sweep/runs" --out "$out/single-report" >/dev/null

python3 "$root/scripts/cluster/same_reports.py" "$out/single" "$out/slurm" "$out/parallel"
