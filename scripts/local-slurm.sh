#!/usr/bin/env bash
# A one-node SLURM cluster with accounting, on localhost only, for the tests:
#   scripts/local-slurm.sh start DIR   installs what is missing, starts munged, MariaDB, slurmdbd,
#                                      slurmctld and slurmd with their state, logs and pid files
#                                      in DIR; prints the `export SLURM_CONF=... PATH=DIR/bin:$PATH`
#                                      that points the SLURM clients at it
#   scripts/local-slurm.sh stop DIR    cancels the jobs left, stops each daemon by its pid file
# Every daemon binds 127.0.0.1 on ports picked free at start; nothing outside DIR is written
# except the Debian packages.
set -euo pipefail

packages=(slurm-wlm slurmdbd munge mariadb-server)
daemons=(munged mariadbd slurmdbd slurmctld slurmd)

starting=""
die() {  # a start that fails stops what it had started
  echo "local-slurm: $*" >&2
  if [ -n "$starting" ]; then starting=""; stop; fi
  exit 1
}

install_missing() {
  local missing=() p
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  [ "$(id -u)" -eq 0 ] || die "missing Debian packages ${missing[*]}; run as root: apt-get install ${missing[*]}"
  echo "local-slurm: installing ${missing[*]}" >&2
  apt-cache show slurm-wlm >/dev/null 2>&1 || apt-get update -qq
  # the packages' own init scripts must not start system-wide daemons: policy-rc.d refuses
  local policy=/usr/sbin/policy-rc.d added=""
  if [ ! -e "$policy" ]; then
    printf '#!/bin/sh\nexit 101\n' > "$policy" && chmod 755 "$policy" && added=1
  fi
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2 \
    || { [ -n "$added" ] && rm -f "$policy"; die "apt-get install ${missing[*]} failed"; }
  [ -n "$added" ] && rm -f "$policy"
  return 0
}

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

wait_for() {  # wait_for SECONDS WHAT COMMAND...: poll COMMAND until it succeeds
  local seconds=$1 what=$2 i
  shift 2
  for ((i = 0; i < seconds * 5; i++)); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.2
  done
  die "$what did not come up within $seconds s (logs in $dir)"
}

start() {
  install_missing
  [ -n "$(ls -A "$dir" 2>/dev/null)" ] && die "$dir is not empty"
  starting=1
  trap '[ -n "$starting" ] && die "a start step failed (logs in $dir/log)"' ERR
  mkdir -p "$dir"/{munge,mysql,state,spool,log,run}
  chmod 700 "$dir" "$dir/munge"
  local ctld_port slurmd_port dbd_port db_port db_pass cpus mem_mb
  ctld_port=$(free_port); slurmd_port=$(free_port); dbd_port=$(free_port); db_port=$(free_port)
  db_pass=$(head -c 18 /dev/urandom | base64 | tr -dc 'A-Za-z0-9')
  cpus=$(nproc)
  mem_mb=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
  local sock="$dir/munge/munge.socket"

  head -c 1024 /dev/urandom > "$dir/munge/munge.key"
  chmod 400 "$dir/munge/munge.key"
  munged --force --socket="$sock" --key-file="$dir/munge/munge.key" --pid-file="$dir/run/munged.pid" \
    --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed"
  wait_for 10 munged test -S "$sock"

  mariadb-install-db --no-defaults --datadir="$dir/mysql" --user="$(id -un)" --skip-test-db \
    --auth-root-authentication-method=socket > "$dir/log/mariadb-install.log" 2>&1
  mariadbd --no-defaults --datadir="$dir/mysql" --socket="$dir/run/mysql.sock" --port="$db_port" \
    --bind-address=127.0.0.1 --pid-file="$dir/run/mariadbd.pid" --log-error="$dir/log/mariadb.log" \
    --user="$(id -un)" > /dev/null 2>&1 &
  wait_for 60 MariaDB mariadb --no-defaults --socket="$dir/run/mysql.sock" -e "select 1"
  mariadb --no-defaults --socket="$dir/run/mysql.sock" -e "
    CREATE USER 'slurm'@'127.0.0.1' IDENTIFIED BY '$db_pass';
    GRANT ALL ON slurm_acct_db.* TO 'slurm'@'127.0.0.1';"

  cat > "$dir/slurmdbd.conf" <<EOF
AuthType=auth/munge
AuthInfo=socket=$sock
DbdHost=localhost
DbdAddr=127.0.0.1
DbdPort=$dbd_port
CommunicationParameters=NoInAddrAny
SlurmUser=$(id -un)
PidFile=$dir/run/slurmdbd.pid
LogFile=$dir/log/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=127.0.0.1
StoragePort=$db_port
StorageUser=slurm
StoragePass=$db_pass
StorageLoc=slurm_acct_db
EOF
  chmod 600 "$dir/slurmdbd.conf"

  cat > "$dir/slurm.conf" <<EOF
ClusterName=pipebench
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SlurmUser=$(id -un)
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
AccountingStoragePort=$dbd_port
AccountingStoragePass=$sock
JobAcctGatherType=jobacct_gather/linux
JobAcctGatherFrequency=30
ReturnToService=2
InactiveLimit=0
MinJobAge=300
KillWait=5
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$dir/slurm.conf"
  # client wrappers that carry SLURM_CONF: the executor's job step drops SLURM_* before its srun
  mkdir -p "$dir/bin"
  local tool
  for tool in sbatch srun sacct squeue scancel scontrol sinfo sacctmgr; do
    printf '#!/bin/sh\nSLURM_CONF=%s exec /usr/bin/%s "$@"\n' "$SLURM_CONF" "$tool" > "$dir/bin/$tool"
    chmod 755 "$dir/bin/$tool"
  done

  slurmdbd  # reads slurmdbd.conf beside $SLURM_CONF
  wait_for 60 slurmdbd sacctmgr -n list cluster
  sacctmgr -i add cluster pipebench > /dev/null
  sacctmgr -i add account pipebench cluster=pipebench > /dev/null
  sacctmgr -i add user "$(id -un)" account=pipebench cluster=pipebench > /dev/null
  slurmctld -f "$SLURM_CONF"
  wait_for 30 slurmctld scontrol ping
  slurmd -f "$SLURM_CONF" -N localhost
  wait_for 60 "slurmd (node idle)" sh -c 'sinfo -h -n localhost -o %T | grep -qx idle'
  check_localhost_only
  starting=""
  echo "export SLURM_CONF=$SLURM_CONF PATH=$dir/bin:\$PATH"
}

check_localhost_only() {  # the daemons bind the address the host name resolves to: insist on 127.0.0.1
  local name pid wide
  for name in "${daemons[@]}"; do
    pid=$(cat "$dir/run/$name.pid")
    wide=$(ss -ltnpH | grep "pid=$pid," | awk '$4 !~ /^127\.0\.0\.1:/ {print $4}' || true)
    if [ -n "$wide" ]; then
      die "$name listened on $wide, beyond localhost (does $(hostname) resolve to 127.0.0.1?); stopped all"
    fi
  done
}

stop_pids() {  # stop_pids NAME...: SIGTERM each pid in DIR/run/NAME.pid, SIGKILL after 20 s
  local name file pid pids=() i
  for name in "$@"; do
    file="$dir/run/$name.pid"
    [ -s "$file" ] || continue
    pid=$(cat "$file")
    case "$pid" in *[!0-9]* | "") die "bad pid file $file" ;; esac
    kill -0 "$pid" 2>/dev/null && kill -TERM "$pid" && pids+=("$pid")
  done
  for pid in "${pids[@]}"; do
    for ((i = 0; i < 200; i++)); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
  done
  for name in "$@"; do rm -f "$dir/run/$name.pid"; done
}

stop() {
  [ -d "$dir" ] || return 0
  export SLURM_CONF="$dir/slurm.conf"
  if [ -s "$dir/run/slurmctld.pid" ] && kill -0 "$(cat "$dir/run/slurmctld.pid")" 2>/dev/null; then
    scancel --cluster=pipebench --full --user="$(id -un)" 2>/dev/null || true
    local i
    for ((i = 0; i < 50; i++)); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.2
    done
  fi
  stop_pids slurmd slurmctld slurmdbd  # then what they depend on
  stop_pids mariadbd munged
}

[ $# -eq 2 ] || die "usage: $0 start|stop DIR"
dir=$(realpath -m "$2")
case "$1" in
  start) start ;;
  stop) stop ;;
  *) die "usage: $0 start|stop DIR" ;;
esac
