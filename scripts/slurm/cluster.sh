#!/usr/bin/env bash
# A real single-node Slurm cluster (munge, slurmctld, slurmd) on this
# machine, for tests and demos of scripts/slurm/submit-study.sh.
#
#   scripts/slurm/cluster.sh start     # install packages when missing (root), start the daemons
#   scripts/slurm/cluster.sh status
#   scripts/slurm/cluster.sh stop      # cancel its jobs, stop the daemons by their pid files
#
# Everything lives under $CABLESPACE_SLURM_DIR (default /tmp/cablespace-slurm):
# slurm.conf, state, spool, logs, pid files, and its own munged (socket, key,
# pid, log and seed files under munge/) and ports (SlurmctldPort/SlurmdPort
# in slurm.conf, the first free pair from 6817), so clusters in different
# directories run side by side. Point Slurm commands at it with
#   export SLURM_CONF=$CABLESPACE_SLURM_DIR/slurm.conf
set -euo pipefail

dir=${CABLESPACE_SLURM_DIR:-/tmp/cablespace-slurm}
conf=$dir/slurm.conf
mdir=$dir/munge
socket=$mdir/munge.socket
munge_pid=$mdir/munged.pid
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

# The daemons of this directory: name, pid file, and a string their command
# line holds (a stale pid may since belong to another process, or to the
# same daemon of another cluster).
daemons="munged:$munge_pid:$socket slurmctld:$dir/run/slurmctld.pid:$conf slurmd:$dir/run/slurmd.pid:$conf"

running() { # name pidfile marker
  local pid cmd
  [ -f "$2" ] || return 1
  pid=$(cat "$2")
  [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 1
  cmd=$(tr '\0' ' ' < "/proc/$pid/cmdline" 2>/dev/null) || return 1
  [ "$(basename "${cmd%% *}")" = "$1" ] && [[ $cmd == *"$3"* ]]
}

stop_by_pidfile() { # name pidfile marker
  local name=$1 pidfile=$2
  if running "$@"; then
    local pid; pid=$(cat "$pidfile")
    kill "$pid"
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && die "$name (pid $pid) did not stop"
    echo "stopped $name (pid $pid)"
  fi
  rm -f "$pidfile"
}

# A start failed: show the tail of the daemon's log, stop what did start.
fail() { # message log
  echo "cluster.sh: $1; last lines of $2:" >&2
  tail -n 15 "$2" 2>/dev/null | sed 's/^/    /' >&2
  stop >/dev/null 2>&1 || true
  exit 1
}

port_free() { [ -z "$(ss -Htln "sport = :$1")" ]; }

write_conf() {
  local node mem port=6817
  node=$(hostname -s)
  mem=$(( $(free -m | awk '/^Mem:/ {print $2}') - 1024 ))
  [ "$mem" -gt 512 ] || mem=512
  # Another cluster (or anything else) may hold the default ports.
  while ! port_free $port || ! port_free $((port + 1)); do
    port=$((port + 2))
    [ $port -lt 6917 ] || die "no free port pair in 6817-6916"
  done
  mkdir -p "$dir"/{state,spool,log,run}
  cat > "$conf" <<CONF
ClusterName=cablespace
SlurmctldHost=$node
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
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

start_munge() {
  # munged runs as the munge user, which must reach the directory (mktemp
  # makes it 0700) and own its files; it refuses a key it does not own.
  mkdir -p "$mdir"
  chmod go+rx "$dir"
  if [ ! -f "$mdir/munge.key" ]; then
    mungekey --create --keyfile="$mdir/munge.key"
  fi
  chown -R munge:munge "$mdir"
  chmod 0755 "$mdir"
  chmod 0400 "$mdir/munge.key"
  runuser -u munge -- /usr/sbin/munged --socket="$socket" --pid-file="$munge_pid" \
    --key-file="$mdir/munge.key" --log-file="$mdir/munged.log" --seed-file="$mdir/munged.seed" \
    || fail "munged did not start" "$mdir/munged.log"
  for _ in $(seq 50); do running munged "$munge_pid" "$socket" && break; sleep 0.1; done
  munge -S "$socket" -n | unmunge -S "$socket" >/dev/null || fail "munge does not work" "$mdir/munged.log"
}

start() {
  install_packages
  local up=() d name pidfile marker
  for d in $daemons; do
    IFS=: read -r name pidfile marker <<< "$d"
    running "$name" "$pidfile" "$marker" && up+=("$name")
  done
  if [ ${#up[@]} = 3 ] && scontrol ping 2>/dev/null | grep -q UP; then
    echo "cluster already running in $dir; export SLURM_CONF=$conf"
    return
  fi
  [ ${#up[@]} = 0 ] || die "cluster in $dir is partly running (${up[*]}); run cluster.sh stop first"
  write_conf
  start_munge
  # Success only when THIS cluster's daemons live and its controller answers.
  local ctld=$dir/run/slurmctld.pid slurmd=$dir/run/slurmd.pid
  slurmctld -i -f "$conf" || fail "slurmctld did not start" "$dir/log/slurmctld.log"
  for _ in $(seq 100); do
    running slurmctld "$ctld" "$conf" && scontrol ping 2>/dev/null | grep -q UP && break
    sleep 0.1
  done
  running slurmctld "$ctld" "$conf" && scontrol ping 2>/dev/null | grep -q UP \
    || fail "slurmctld did not come up" "$dir/log/slurmctld.log"
  slurmd -f "$conf" || fail "slurmd did not start" "$dir/log/slurmd.log"
  for _ in $(seq 200); do
    running slurmd "$slurmd" "$conf" && sinfo -h -o %t 2>/dev/null | grep -q idle && break
    sleep 0.1
  done
  running slurmd "$slurmd" "$conf" && sinfo -h -o %t 2>/dev/null | grep -q idle \
    || fail "the node did not become idle" "$dir/log/slurmd.log"
  echo "cluster up in $dir: node $(hostname -s), $(nproc) CPUs, ports $(awk -F= '/^Slurm(ctld|d)Port/ {printf "%s ", $2}' "$conf"); export SLURM_CONF=$conf"
}

stop() {
  local any=0 d name pidfile marker
  for d in $daemons; do
    IFS=: read -r name pidfile marker <<< "$d"
    running "$name" "$pidfile" "$marker" && any=1
  done
  if [ $any = 0 ]; then
    echo "no cluster running in $dir"
    rm -f "$munge_pid" "$dir"/run/*.pid
    return
  fi
  # Cancel the jobs first: stopping slurmd would leave their slurmstepd and
  # task processes running.
  if running slurmctld "$dir/run/slurmctld.pid" "$conf"; then
    local jobs
    jobs=$(squeue -h -o %F 2>/dev/null | sort -u)
    if [ -n "$jobs" ]; then
      echo "cancelling jobs $(echo $jobs)"
      # shellcheck disable=SC2086
      scancel $jobs || true
      for _ in $(seq 100); do [ -z "$(squeue -h -o %F 2>/dev/null)" ] && break; sleep 0.1; done
    fi
  fi
  # A job's slurmstepd keeps a socket in the spool until it exits.
  for _ in $(seq 50); do compgen -G "$dir/spool/$(hostname -s)_[0-9]*" >/dev/null || break; sleep 0.1; done
  stop_by_pidfile slurmd "$dir/run/slurmd.pid" "$conf"
  stop_by_pidfile slurmctld "$dir/run/slurmctld.pid" "$conf"
  stop_by_pidfile munged "$munge_pid" "$socket"
}

status() {
  local up=0 d name pidfile marker
  for d in $daemons; do
    IFS=: read -r name pidfile marker <<< "$d"
    if running "$name" "$pidfile" "$marker"; then echo "$name: running (pid $(cat "$pidfile"))"; else echo "$name: stopped"; up=1; fi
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
