#!/usr/bin/env bash
# A real single-node Slurm cluster (munge, slurmctld, slurmd) on this
# machine, for tests and demos of scripts/slurm/submit-study.sh.
#
#   scripts/slurm/cluster.sh start     # install packages when missing (root), start the daemons
#   scripts/slurm/cluster.sh status
#   scripts/slurm/cluster.sh stop      # stop them by their pid files
#
# Everything lives under $CABLESPACE_SLURM_DIR (default /tmp/cablespace-slurm):
# slurm.conf, state, spool, logs, pid files. Point Slurm commands at it with
#   export SLURM_CONF=$CABLESPACE_SLURM_DIR/slurm.conf
set -euo pipefail

dir=${CABLESPACE_SLURM_DIR:-/tmp/cablespace-slurm}
conf=$dir/slurm.conf
munge_pid=/run/munge/munged.pid
export SLURM_CONF=$conf

die() { echo "cluster.sh: $*" >&2; exit 1; }

install_packages() {
  local missing=()
  for p in slurmd slurmctld slurm-client munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return
  [ "$(id -u)" = 0 ] || die "needs the Debian packages ${missing[*]} (run as root to install them)"
  echo "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

running() { # pidfile
  [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null
}

stop_by_pidfile() { # name pidfile
  local name=$1 pidfile=$2
  if running "$pidfile"; then
    local pid; pid=$(cat "$pidfile")
    kill "$pid"
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && die "$name (pid $pid) did not stop"
    echo "stopped $name (pid $pid)"
  fi
  rm -f "$pidfile"
}

write_conf() {
  local node mem
  node=$(hostname -s)
  mem=$(( $(free -m | awk '/^Mem:/ {print $2}') - 1024 ))
  [ "$mem" -gt 512 ] || mem=512
  mkdir -p "$dir"/{state,spool,log,run}
  cat > "$conf" <<CONF
ClusterName=cablespace
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
MailProg=/bin/true
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
NodeName=$node CPUs=$(nproc) RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
  # The node name must resolve to this machine.
  if ! getent hosts "$node" >/dev/null; then
    [ "$(id -u)" = 0 ] || die "$node does not resolve; add it to /etc/hosts"
    echo "127.0.0.1 $node" >> /etc/hosts
  fi
}

start() {
  install_packages
  write_conf
  # munge: a key, its run directory, the daemon as the munge user.
  [ -f /etc/munge/munge.key ] || mungekey --create
  mkdir -p /run/munge && chown munge:munge /run/munge
  if ! running "$munge_pid"; then
    runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 50); do running "$munge_pid" && break; sleep 0.1; done
  fi
  munge -n | unmunge >/dev/null || die "munge does not work"
  if ! running "$dir/run/slurmctld.pid"; then
    slurmctld -i -f "$conf"
  fi
  for _ in $(seq 100); do scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.1; done
  scontrol ping | grep -q UP || die "slurmctld did not come up (see $dir/log/slurmctld.log)"
  if ! running "$dir/run/slurmd.pid"; then
    slurmd -f "$conf"
  fi
  for _ in $(seq 200); do sinfo -h -o %t 2>/dev/null | grep -q idle && break; sleep 0.1; done
  sinfo -h -o %t | grep -q idle || die "the node did not become idle (see $dir/log/slurmd.log)"
  echo "cluster up: node $(hostname -s), $(nproc) CPUs; export SLURM_CONF=$conf"
}

stop() {
  stop_by_pidfile slurmd "$dir/run/slurmd.pid"
  stop_by_pidfile slurmctld "$dir/run/slurmctld.pid"
  stop_by_pidfile munged "$munge_pid"
}

status() {
  local up=0
  for d in "munged:$munge_pid" "slurmctld:$dir/run/slurmctld.pid" "slurmd:$dir/run/slurmd.pid"; do
    if running "${d#*:}"; then echo "${d%%:*}: running (pid $(cat "${d#*:}"))"; else echo "${d%%:*}: stopped"; up=1; fi
  done
  [ $up = 0 ] && sinfo
  return $up
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) status ;;
  *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
