#!/usr/bin/env bash
# A one-node Slurm cluster on this machine for tests and trials: munged + slurmctld +
# slurmd (Debian's slurm-wlm and munge), all state, sockets and logs in one private
# folder, on private ports, so the system's /etc/slurm and any real cluster are untouched.
#
#   tools/slurm/local-cluster.sh start   # configures, starts, waits until the node is idle
#   tools/slurm/local-cluster.sh stop    # stops the three daemons, keeps the logs
#   tools/slurm/local-cluster.sh env     # prints `export SLURM_CONF=...` for sbatch/squeue
#
# Environment: PROBGRASP_SLURM_DIR (default /tmp/probgrasp-slurm), PROBGRASP_SLURM_PORT
# (slurmctld port, default 6917; slurmd uses +1). Runs as the current user (root in CI):
# the daemons' SlurmUser is that user. CPUs: nproc. The partition is called `local`.
set -euo pipefail

dir="${PROBGRASP_SLURM_DIR:-/tmp/probgrasp-slurm}"
port="${PROBGRASP_SLURM_PORT:-6917}"
conf="$dir/slurm.conf"
host="$(hostname -s)"
user="$(id -un)"

need() { command -v "$1" >/dev/null || { echo "local-cluster.sh: $1 not found (install slurm-wlm and munge: tools/install-deps.sh)" >&2; exit 1; }; }

write_config() {
  mkdir -p "$dir"/{munge,state,spool,log}
  chmod 700 "$dir/munge"
  if [ ! -f "$dir/munge/munge.key" ]; then
    # A private key: the daemons and clients of this cluster are all local.
    dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
    chmod 400 "$dir/munge/munge.key"
  fi
  local mem
  mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
  cat >"$conf" <<CONF
# Written by tools/slurm/local-cluster.sh: one node, no accounting, no cgroups.
ClusterName=probgrasp-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
KillWait=5
MinJobAge=300
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
}

is_running() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

start() {
  need munged; need slurmctld; need slurmd; need sinfo
  if is_running "$dir/slurmctld.pid" && is_running "$dir/slurmd.pid"; then
    echo "local-cluster.sh: already running (SLURM_CONF=$conf)"; return 0
  fi
  write_config
  if ! is_running "$dir/munged.pid"; then
    munged --force --key-file "$dir/munge/munge.key" --socket "$dir/munge/munge.socket" \
      --pid-file "$dir/munged.pid" --log-file "$dir/log/munged.log" --seed-file "$dir/munge/munge.seed"
  fi
  export SLURM_CONF="$conf"
  is_running "$dir/slurmctld.pid" || slurmctld -i -f "$conf"
  is_running "$dir/slurmd.pid" || slurmd -f "$conf"
  # Wait until the node accepts work.
  for _ in $(seq 1 60); do
    state=$(sinfo -h -N -o '%t' 2>/dev/null | head -n1 || true)
    case "$state" in idle|mix|alloc) echo "local-cluster.sh: node $host $state (SLURM_CONF=$conf)"; return 0 ;; esac
    sleep 1
  done
  echo "local-cluster.sh: the node did not come up; logs in $dir/log:" >&2
  tail -n 20 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
  exit 1
}

stop_one() {
  local pidfile="$dir/$1.pid"
  if is_running "$pidfile"; then
    local pid; pid=$(cat "$pidfile")
    kill "$pid"
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
  fi
  rm -f "$pidfile"
}

stop() {
  stop_one slurmd
  stop_one slurmctld
  stop_one munged
  echo "local-cluster.sh: stopped (logs in $dir/log)"
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  env) echo "export SLURM_CONF=$conf" ;;
  *) echo "usage: tools/slurm/local-cluster.sh start|stop|env" >&2; exit 2 ;;
esac
