#!/usr/bin/env bash
# Starts (or stops) a one-node Slurm cluster on this machine, for the CI test of job arrays
# (`.ci/slurm-test.sh`) and for trying `contrib/slurm/sweep.sbatch` without a cluster.
# Debian's packages: slurmctld, slurmd, slurm-client, munge. Runs as root; everything it writes
# lives under $SLURM_LAB_DIR (default /tmp/chaoslab-slurm).
#   one-node-cluster.sh start   # writes slurm.conf, starts munged, slurmctld, slurmd; waits for the node
#   one-node-cluster.sh stop    # stops the three daemons
set -euo pipefail
dir=${SLURM_LAB_DIR:-/tmp/chaoslab-slurm}
conf=/etc/slurm/slurm.conf
node=$(hostname -s)
cpus=$(nproc)
mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))

stop() {
  for d in slurmd slurmctld munged; do
    if [ -f "$dir/$d.pid" ]; then
      kill "$(cat "$dir/$d.pid")" 2>/dev/null || true
      rm -f "$dir/$d.pid"
    fi
  done
  pkill -x slurmd 2>/dev/null || true
  pkill -x slurmctld 2>/dev/null || true
  # munged only if this script started it (a machine's own munge service is left alone).
  local names=(slurmd slurmctld)
  if [ -f "$dir/munged.started" ]; then
    pkill -x munged 2>/dev/null || true
    rm -f "$dir/munged.started"
    names+=(munged)
  fi
  # Wait until they are gone (a daemon still shutting down would confuse the next start).
  for _ in $(seq 1 50); do
    local left=0
    for d in "${names[@]}"; do pgrep -x "$d" >/dev/null && left=1; done
    [ "$left" -eq 0 ] && return 0
    sleep 0.2
  done
  for d in "${names[@]}"; do pkill -9 -x "$d" 2>/dev/null || true; done
}

start() {
  mkdir -p "$dir"/{state,spool,log} /run/munge /var/lib/munge /var/log/munge /etc/munge
  if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
  fi
  chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge 2>/dev/null || true
  chmod 0400 /etc/munge/munge.key
  chmod 0700 /etc/munge
  cat > "$conf" <<CONF
ClusterName=chaoslab
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=300
KillWait=10
Waittime=0
NodeName=$node CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=lab Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
  rm -f /etc/slurm/cgroup.conf
  # Start munged unless one runs with its socket (one still exiting is waited for).
  for _ in $(seq 1 50); do
    if pgrep -x munged >/dev/null; then
      [ -S /run/munge/munge.socket.2 ] && break
    else
      runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid 2>/dev/null \
        || /usr/sbin/munged --force
      touch "$dir/munged.started"
    fi
    sleep 0.2
  done
  [ -S /run/munge/munge.socket.2 ] || { echo "one-node-cluster: munged did not start" >&2; return 1; }
  /usr/sbin/slurmctld -i
  /usr/sbin/slurmd
  for _ in $(seq 1 60); do
    if sinfo -h -N -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
      sinfo
      return 0
    fi
    sleep 1
  done
  echo "one-node-cluster: node $node did not come up in 60 s" >&2
  sinfo -N -l >&2 || true
  tail -n 30 "$dir"/log/*.log >&2 || true
  return 1
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  *) echo "usage: $0 start|stop" >&2; exit 2 ;;
esac
