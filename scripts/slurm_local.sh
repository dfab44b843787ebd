#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for `sdslam sweep --backend slurm` and its test
# (docs/experiments.md). Needs Debian's slurm-wlm and munge, and root.
#
#   scripts/slurm_local.sh start   # munged, slurmctld and slurmd; prints the SLURM_CONF to export
#   scripts/slurm_local.sh status
#   scripts/slurm_local.sh stop    # stops the daemons this script started
#
# Everything lives in $SDSLAM_SLURM_DIR (default /tmp/sdslam-slurm): slurm.conf, state, logs.
# No system file is written: commands find the cluster through SLURM_CONF.
set -euo pipefail
DIR=${SDSLAM_SLURM_DIR:-/tmp/sdslam-slurm}
CONF=$DIR/slurm.conf
cmd=${1:-}

need() { command -v "$1" >/dev/null 2>&1 || { echo "slurm_local.sh: $1 not found ($2)" >&2; exit 77; }; }

start() {
  need slurmctld "apt-get install slurm-wlm munge"
  need slurmd "apt-get install slurm-wlm munge"
  need munged "apt-get install munge"
  [ "$(id -u)" -eq 0 ] || { echo "slurm_local.sh: run as root (the daemons run as root here)" >&2; exit 1; }
  mkdir -p "$DIR/state" "$DIR/spool"
  # munge: a key if the machine has none, then the daemon (--force: also when the key's
  # directory permissions are not what munged prefers, as in containers).
  if [ ! -s /etc/munge/munge.key ]; then
    if command -v mungekey >/dev/null 2>&1; then mungekey --create --force >/dev/null 2>&1 || true; fi
    [ -s /etc/munge/munge.key ] || { mkdir -p /etc/munge; dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none; }
    chmod 400 /etc/munge/munge.key
  fi
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  if ! pgrep -x munged >/dev/null; then
    munged --force
    echo started > "$DIR/munged.ours"
  fi
  local host cpus mem
  host=$(hostname -s)
  cpus=$(nproc)
  mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 256 ))
  cat > "$CONF" <<EOF
# written by sdslam scripts/slurm_local.sh: a one-node cluster for tests
ClusterName=sdslam
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/slurmctld.log
SlurmdLogFile=$DIR/slurmd.log
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF=$CONF
  pgrep -x slurmctld >/dev/null || slurmctld -f "$CONF"
  pgrep -x slurmd >/dev/null || slurmd -f "$CONF"
  # Wait until the node takes jobs.
  for _ in $(seq 1 60); do
    if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then
      echo "slurm_local.sh: one-node cluster up ($host, $cpus CPUs, ${mem} MB); export SLURM_CONF=$CONF"
      return 0
    fi
    sleep 1
  done
  echo "slurm_local.sh: the node did not come up; see $DIR/slurmctld.log and $DIR/slurmd.log" >&2
  sinfo >&2 || true
  exit 1
}

stop() {
  for d in slurmd slurmctld; do
    if [ -s "$DIR/$d.pid" ]; then kill "$(cat "$DIR/$d.pid")" 2>/dev/null || true; fi
  done
  sleep 1
  if [ -f "$DIR/munged.ours" ]; then pkill -x munged 2>/dev/null || true; rm -f "$DIR/munged.ours"; fi
  echo "slurm_local.sh: stopped"
}

case "$cmd" in
  start) start ;;
  stop) stop ;;
  status) SLURM_CONF=$CONF sinfo ;;
  *) echo "usage: scripts/slurm_local.sh start|stop|status" >&2; exit 2 ;;
esac
