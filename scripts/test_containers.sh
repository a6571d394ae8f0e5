#!/usr/bin/env bash
# The compose scenario on a real Docker engine that this script starts for itself, inside a
# network namespace of its own (never the machine's root one), and stops again at exit.
#
#   sudo scripts/test_containers.sh [--debian 13|12] [--repeat N]
#                                   [--short-only|--full-only|--realtime-only [--realtime-seconds S]
#                                    [--realtime-cases LIST] [--sample-threads]
#                                    [--server-loss kill|pause|none]] [--engine-latency]
#                                   [--uid U --gid G] [--commit REV] [--rebuild-base]
#                                   [--temporary-data-root] [--containers-profile FILE]
#                                   [--realtime-overlay FILE] [--keep-logs]
#
# --debian picks the image's Debian release: 13 (Fast DDS 3.1.2, the default) or 12 (2.9.1).
# The image is built from the working tree, or with --commit from that commit alone (exported
# with git archive), which keeps unfinished edits out of a measurement. --containers-profile
# mounts FILE over the image's profiles/containers.xml in the UDP runs (to compare a profile
# without building the image again). --realtime-overlay uses FILE in place of
# docker/docker-compose.realtime.yml (other real-time budgets, for instance). --keep-logs keeps the work folder (every container's log)
# when the test passes too; it is always kept when it fails. --realtime-only runs the real-time
# cases alone: centralized and decentralized, over UDP between containers and over shared memory
# with host IPC, then centralized with discovery through two discovery servers, the first killed
# halfway through; S seconds each (35 by default), --repeat times, each checked against the
# real-time targets (scripts/realtime_targets.py, docs/containers.md). --realtime-cases picks
# some of them (implies --realtime-only): a comma-separated list of centralized_udp,
# centralized_shm, decentralized_udp, decentralized_shm and centralized_ds. --sample-threads
# records every container thread's CPU and runnable wait over each real-time run, every 0.1 s
# (tests/manual/sample_threads.py; <case>.threads.csv in the work folder, kept). --server-loss
# is how the discovery case loses its first server: kill its container, pause it (frozen,
# silent, its network left as it was), or none (the same run with both servers throughout). --engine-latency runs no scenario: it measures, with
# cyclictest on the host (one SCHED_FIFO thread per CPU), the wake-up latency while the engine
# pauses, unpauses and kills an idle container on the bridge, beside runs with nothing done.
# Phases (each one timed):
#   install   docker.io, docker-compose, mmdebstrap if missing, starting no service;
#   base      debian:13 (or 12) made with mmdebstrap from the mirrors of this machine's apt
#             sources (no registry is needed), cached under ${XDG_CACHE_HOME:-~/.cache}/coop-dds
#             and imported;
#   engine    dockerd in namespace coop-engine-<pid> with its own cgroup mounts, IPC and
#             /dev/shm; its sockets, pid file and logs in a temporary folder;
#   build     docker-compose build (two stages); apt in the build reaches the mirror through
#             docker/apt_proxy.py (a Unix socket across the namespaces, the apt hosts only);
#   runs      docker-compose.yml (UDP between containers), docker-compose.shm.yml (shared
#             memory), the four-arm variant, DDS Security (docker-compose.secure.yml, with a
#             security folder made by scripts/make_security.sh), each on a 2 s scenario, and a
#             5 s real-time run; then
#             the full scenario over UDP (--repeat times) and over shared memory. Each run
#             checks every container's exit code, the exit code of
#             `up --exit-code-from recorder`, the owner of the results, and (lockstep) that the
#             time series is byte-identical to `coop run` of the same scenario in the image;
#             UDP runs report the RcvbufErrors of each container's namespace;
#   check     the root namespace's links, routes, packet filter rules and forwarding sysctls
#             are the same as before.
# Exit 0 when everything passed, 1 otherwise. docs/containers.md describes it.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)

release=13
repeat=1
short_only=0
full_only=0
rebuild_base=0
temporary_data_root=0
uid=${SUDO_UID:-$(id -u)}
gid=${SUDO_GID:-$(id -g)}
commit=""
containers_profile=""
realtime_overlay=""
keep_logs=0
realtime_only=0
realtime_seconds=35
realtime_cases=centralized_udp,centralized_shm,decentralized_udp,decentralized_shm,centralized_ds
sample_threads=0
server_loss=kill
engine_latency=0
usage() { sed -n '5,11p' "$0" | sed 's/^# *//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --debian) release=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    --short-only) short_only=1; shift ;;
    --full-only) full_only=1; shift ;;
    --realtime-only) realtime_only=1; shift ;;
    --realtime-seconds) realtime_seconds=$2; shift 2 ;;
    --realtime-cases) realtime_cases=$2; realtime_only=1; shift 2 ;;
    --sample-threads) sample_threads=1; keep_logs=1; shift ;;
    --server-loss) server_loss=$2; shift 2 ;;
    --engine-latency) engine_latency=1; shift ;;
    --uid) uid=$2; shift 2 ;;
    --gid) gid=$2; shift 2 ;;
    --rebuild-base) rebuild_base=1; shift ;;
    --commit) commit=$2; shift 2 ;;
    --containers-profile) containers_profile=$(realpath "$2"); shift 2 ;;
    --realtime-overlay) realtime_overlay=$(realpath "$2"); shift 2 ;;
    --temporary-data-root) temporary_data_root=1; shift ;;
    --keep-logs) keep_logs=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "test_containers: error: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
if ! [[ "$realtime_seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "test_containers: error: --realtime-seconds needs a whole number of seconds >= 1, got '$realtime_seconds'" >&2
  exit 2
fi
if ! [[ "$repeat" =~ ^[1-9][0-9]*$ ]]; then
  echo "test_containers: error: --repeat needs a whole number >= 1, got '$repeat'" >&2
  exit 2
fi
for case_name in ${realtime_cases//,/ }; do
  case $case_name in
    centralized_udp|centralized_shm|decentralized_udp|decentralized_shm|centralized_ds) ;;
    *) echo "test_containers: error: --realtime-cases: unknown case '$case_name' (centralized_udp, centralized_shm, decentralized_udp, decentralized_shm, centralized_ds)" >&2
       exit 2 ;;
  esac
done
case $server_loss in
  kill|pause|none) ;;
  *) echo "test_containers: error: --server-loss takes kill, pause or none, got '$server_loss'" >&2; exit 2 ;;
esac
case $release in
  12) codename=bookworm ;;
  13) codename=trixie ;;
  *) echo "test_containers: error: --debian takes 12 or 13, got '$release'" >&2; exit 2 ;;
esac
export COOP_DEBIAN_RELEASE=$release  # the image's build argument (docker-compose.yml)
if [ "$(id -u)" -ne 0 ]; then
  echo "test_containers: error: needs root (network namespaces, dockerd)" >&2
  exit 2
fi

docker_bin=/usr/bin/docker  # Debian's client (another `docker` may come first on PATH)
cache=${XDG_CACHE_HOME:-$HOME/.cache}/coop-dds
base_tar=$cache/debian-$release-minbase.tar
ns=coop-engine-$$
work=$(mktemp -d /tmp/coop_containers.XXXXXX)
export DOCKER_HOST=unix://$work/docker.sock
# Debian's client (docker-compose builds with the `docker` first on PATH).
mkdir -p "$work/bin"
ln -s "$docker_bin" "$work/bin/docker"
export PATH=$work/bin:$PATH
data_root=$cache/docker-data-root
[ "$temporary_data_root" -eq 1 ] && data_root=$work/data-root
log() { echo "test_containers: $*"; }
fail() { log "FAIL: $*"; failures+=("$*"); }
seconds_since() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }
results_rel=containers_test
results=$repo/results/$results_rel
if [ -n "$commit" ]; then
  # The commit's files alone; the results still go to the repository's results/.
  mkdir -p "$work/src" "$repo/results"
  git -C "$repo" archive --format=tar "$commit" | tar -x -C "$work/src"
  ln -s "$repo/results" "$work/src/results"
  log "sources: $(git -C "$repo" rev-parse --short "$commit") (git archive)"
  cd "$work/src"
fi
failures=()
timings=()
runs_done=0
runs_passed=0
proxy_pids=()


# Runs "$@" as phase $1 and records how long it took.
phase() {
  local name=$1 start took
  shift
  start=$(date +%s.%N)
  "$@"
  took=$(seconds_since "$start")
  timings+=("$(printf '%-28s %7s s' "$name" "$took")")
  log "phase $name: $took s"
}

# --- install ---------------------------------------------------------------------------------
install_packages() {
  local missing=() p
  for p in docker.io docker-compose mmdebstrap python3-yaml; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
      missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  # A policy-rc.d that exits 101 forbids every service start during the installation; keep the
  # machine's own when it already does so.
  local policy=/usr/sbin/policy-rc.d placed=0 answer=0
  [ -x $policy ] && { $policy docker start >/dev/null 2>&1 || answer=$?; }
  if [ "$answer" != 101 ]; then
    [ -e $policy ] && mv $policy "$work/policy-rc.d.saved"
    printf '#!/bin/sh\nexit 101\n' >$policy
    chmod 755 $policy
    placed=1
  fi
  local before
  before=$(pgrep -x dockerd || true)
  log "installing ${missing[*]} (service starts refused by $policy)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" \
    >"$work/apt.log"
  if [ $placed -eq 1 ]; then
    rm -f $policy
    [ -e "$work/policy-rc.d.saved" ] && mv "$work/policy-rc.d.saved" $policy
  fi
  if [ "$(pgrep -x dockerd || true)" != "$before" ]; then
    echo "test_containers: error: installing docker.io started a dockerd; stop it" >&2
    exit 1
  fi
}

# --- the root namespace, before and after ---------------------------------------------------
root_namespace_state() {
  echo "## links"; ip -o link show | sed 's/ qlen [0-9]*//'
  echo "## addresses"; ip -o addr show
  echo "## routes"; ip route show table all; ip -6 route show table all
  echo "## rules"; ip rule show; ip -6 rule show
  if command -v nft >/dev/null; then echo "## nft"; nft list ruleset; fi
  local save
  for save in iptables-nft-save ip6tables-nft-save iptables-legacy-save ip6tables-legacy-save; do
    command -v $save >/dev/null || continue
    echo "## $save"
    $save 2>&1 | { grep -v '^#' || true; } | sed 's/\[[0-9]*:[0-9]*\]//'
  done
  echo "## sysctls"
  sysctl net.ipv4.ip_forward net.ipv4.conf.all.forwarding net.ipv4.conf.default.forwarding \
    net.ipv6.conf.all.forwarding net.ipv6.conf.default.forwarding 2>&1
  sysctl -a 2>/dev/null | grep -E '^net\.bridge\.' || true
}

# --- base image -------------------------------------------------------------------------------
. scripts/apt_sources.sh  # suite_sources, apt_hosts (the working folder is the repository)

make_base_tar() {
  if [ -s "$base_tar" ] && [ "$rebuild_base" -eq 0 ]; then
    log "base: reusing $base_tar"
    return 0
  fi
  mkdir -p "$cache"
  local sources
  mapfile -t sources < <(suite_sources "$codename")
  [ ${#sources[@]} -gt 0 ] || { log "no Debian archive in this machine's apt sources"; return 1; }
  log "base: mmdebstrap minbase $codename from this machine's mirrors"
  mmdebstrap --variant=minbase --quiet --format=tar "$codename" "$base_tar.partial.tar" \
    "${sources[@]}"
  mv "$base_tar.partial.tar" "$base_tar"
}

import_base() {
  if "$docker_bin" image inspect "debian:$release" >/dev/null 2>&1 && [ "$rebuild_base" -eq 0 ]; then
    log "base: debian:$release already in the engine"
    return 0
  fi
  # docker import keeps no environment: PATH must be given back, or the Dockerfile's
  # ENV PATH=...:$PATH loses the system folders.
  "$docker_bin" import \
    --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
    --change 'CMD ["bash"]' "$base_tar" "debian:$release" >/dev/null
}

# --- the engine -------------------------------------------------------------------------------
# With real-time group scheduling (cgroup v1), the engine's cgroup needs real-time time of its
# own to hand to the containers of docker-compose.realtime.yml (the sum of their shares): all
# the kernel has (sched_rt_runtime_us). No packet filter rules: the containers reach only each
# other and the apt relay on the bridge's gateway, and without rules the bridge forwards their
# datagrams without connection tracking (docs/containers.md, Real-time budgets).
engine_options() {
  local options="--iptables=false" rt
  if [ -e /sys/fs/cgroup/cpu/cpu.rt_runtime_us ]; then
    rt=$(cat /proc/sys/kernel/sched_rt_runtime_us)
    [ "$rt" -gt 0 ] || rt=950000  # -1: the kernel sets no limit; the engine still needs a figure
    options+=" --cpu-rt-runtime=$rt"
  fi
  echo "$options"
}

start_engine() {
  mkdir -p "$data_root" "$work/exec"
  ip netns add "$ns"
  ip netns exec "$ns" ip link set lo up
  # `ip netns exec` mounts a /sys of the namespace, without the cgroup hierarchies: mount them
  # again (private to this mount namespace) before dockerd starts.
  ip netns exec "$ns" unshare --ipc --mount --propagation private sh -ec '
    mount -t tmpfs cgroup_root /sys/fs/cgroup
    for c in cpu cpuacct cpuset memory devices freezer blkio pids; do
      mkdir -p /sys/fs/cgroup/$c; mount -t cgroup -o $c cgroup /sys/fs/cgroup/$c
    done
    mkdir -p /sys/fs/cgroup/systemd; mount -t cgroup -o none,name=systemd cgroup /sys/fs/cgroup/systemd
    mount -t tmpfs -o mode=1777,size=1g shm /dev/shm
    exec dockerd --data-root "$1" --exec-root "$2/exec" --pidfile "$2/dockerd.pid" \
      -H "unix://$2/docker.sock" --storage-driver overlay2 $3 >"$2/dockerd.log" 2>&1' \
    sh "$data_root" "$work" "$(engine_options)" &
  local i
  for i in $(seq 1 120); do
    "$docker_bin" version >/dev/null 2>&1 && break
    sleep 0.5
  done
  "$docker_bin" version >/dev/null || { tail -20 "$work/dockerd.log"; return 1; }
  log "engine: dockerd $(cat "$work/dockerd.pid") in namespace $ns"
}

stop_engine() {
  local i pid
  for pid in "${proxy_pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  if [ -s "$work/dockerd.pid" ]; then
    pid=$(cat "$work/dockerd.pid")
    kill "$pid" 2>/dev/null || true
    for i in $(seq 1 60); do kill -0 "$pid" 2>/dev/null || break; sleep 0.5; done
    kill -9 "$pid" 2>/dev/null || true
  fi
  wait 2>/dev/null || true
  ip netns del "$ns" 2>/dev/null || true
}

cleanup() {
  local rc=$?
  stop_engine
  if [ $rc -eq 0 ] && [ "$keep_logs" -eq 0 ]; then
    rm -rf "$work"
  else
    rm -rf "$work/exec"
    echo "test_containers: logs kept in $work" >&2
  fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# apt inside `docker build` reaches the mirror through a relay on the bridge's gateway.
start_apt_proxy() {
  local hosts=() h gateway
  mapfile -t hosts < <(apt_hosts)
  local allow=()
  for h in "${hosts[@]}"; do allow+=(--allow "$h"); done
  /usr/bin/python3 docker/apt_proxy.py serve --socket "$work/apt_proxy.sock" "${allow[@]}" \
    2>"$work/apt_proxy.log" &
  proxy_pids+=($!)
  # The relay listens on the default bridge's own address, read from the interface in the
  # engine's namespace: a new engine's `docker network inspect bridge` lists no gateway (only the
  # subnet) until later, and a bridge still being set up has no address yet. Without one, apt
  # in the build would go around the relay ("Temporary failure resolving").
  local i
  for i in $(seq 1 50); do
    gateway=$(ip netns exec "$ns" ip -4 -o addr show dev docker0 2>/dev/null |
      awk '{ split($4, a, "/"); print a[1]; exit }')
    [ -n "$gateway" ] && break
    sleep 0.2
  done
  [ -n "$gateway" ] || { log "the engine's bridge docker0 has no IPv4 address after 10 s"; return 1; }
  ip netns exec "$ns" /usr/bin/python3 docker/apt_proxy.py relay --socket "$work/apt_proxy.sock" \
    --listen "$gateway:3142" 2>>"$work/apt_proxy.log" &
  proxy_pids+=($!)
  apt_proxy_url=http://$gateway:3142
  # The build starts only once a request through both halves gets an answer from the first apt
  # host: a build that finds no relay yet would fail on its first apt step.
  local answer=""
  for i in $(seq 1 50); do
    answer=$(ip netns exec "$ns" /usr/bin/python3 - "$gateway" "${hosts[0]}" <<'PROBE' 2>/dev/null || true
import socket, sys
gateway, host = sys.argv[1], sys.argv[2]
with socket.create_connection((gateway, 3142), timeout=5) as s:
    s.sendall(f"HEAD http://{host}/ HTTP/1.0\r\nHost: {host}\r\n\r\n".encode())
    print(s.recv(64).split(b"\r\n")[0].decode())
PROBE
    )
    [[ "$answer" == HTTP/* ]] && break
    sleep 0.2
  done
  [[ "$answer" == HTTP/* ]] ||
    { log "the apt relay at $apt_proxy_url does not reach ${hosts[0]} after 10 s"; return 1; }
  log "apt relay: $apt_proxy_url (${hosts[0]} answers: $answer)"
}

# --- image -------------------------------------------------------------------------------------
build_image() {
  docker-compose -p coop-udp -f docker/docker-compose.yml build \
    --build-arg "http_proxy=$apt_proxy_url" >"$work/build.log" 2>&1 ||
    { tail -40 "$work/build.log"; return 1; }
  local missing
  missing=$("$docker_bin" run --rm coop-dds:latest sh -c 'ldd /opt/coop-dds/bin/*' |
    grep 'not found' || true)
  [ -z "$missing" ] || fail "the runtime image lacks libraries: $missing"
  log "image: $("$docker_bin" run --rm coop-dds:latest coop --version) on Debian $release"
  if "$docker_bin" run --rm coop-dds:latest sh -c 'command -v c++ || command -v cmake' \
      >/dev/null; then
    fail "the runtime image contains a compiler or cmake"
  fi
}

# --- runs --------------------------------------------------------------------------------------
# Writes a compose file that appends "$@" to every service's command (the short scenario) and,
# with --containers-profile, mounts that file over the image's profiles/containers.xml.
# extra_arguments_file OUT [ARG...]: a compose file that appends ARGs to every service's command;
# with $stats_run set, each node also writes its statistics to results/<run>/stats_<service>.json.
extra_arguments_file() {
  local out=$1
  shift
  docker-compose "${compose_files[@]}" config | /usr/bin/python3 -c '
import sys, yaml
out, profile, results, stats_run, extra = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5:]
services = yaml.safe_load(sys.stdin)["services"]
doc = {"services": {}}
for name, service in services.items():
    if name.startswith("discovery"):  # the servers take no node arguments
        continue
    command = [str(c) for c in service["command"]] + extra
    volumes = [f"{profile}:/opt/coop-dds/profiles/containers.xml:ro"] if profile else []
    if stats_run and name != "recorder":  # the recorder writes its own into the summary
        command += ["--stats-out", f"/results/{stats_run}/stats_{name}.json"]
        volumes.append(f"{results}:/results")
    doc["services"][name] = {"command": command}
    if volumes:
        doc["services"][name]["volumes"] = volumes
yaml.safe_dump(doc, open(out, "w"))' "$out" "$containers_profile" "$repo/results" "${stats_run:-}" "$@"
}

# Samples /proc/<pid>/net/snmp of each running container (its network namespace) until they
# stop; the last sample of each holds its totals. One `docker inspect` per poll gives every
# container's pid and service: a short real-time run ends within seconds, and a call per
# container under load missed a node's threads altogether.
sample_udp_counters() {
  local project=$1 out=$2 id pid service polls=0
  mkdir -p "$out" "$out.sched"
  while [ $polls -lt 3000 ]; do
    local running=0 ids
    polls=$((polls + 1))
    ids=$(project_containers "$project" -q)
    while read -r id pid service; do
      [ -n "$id" ] && [ "${pid:-0}" -gt 0 ] || continue
      running=1
      grep '^Udp:' "/proc/$pid/net/snmp" >"$out/$id.tmp" 2>/dev/null &&
        mv "$out/$id.tmp" "$out/$id"
      # Every thread's real-time priority and policy (1: SCHED_FIFO), as the host sees them.
      { echo "$service"; sed 's/^.*) //' "/proc/$pid/task/"*/stat 2>/dev/null |
        awk '{ print $38, $39 }'; } >"$out.sched/$id.tmp" &&
        [ "$(wc -l <"$out.sched/$id.tmp")" -gt 1 ] && mv "$out.sched/$id.tmp" "$out.sched/$id"
    done < <([ -n "$ids" ] && "$docker_bin" inspect -f \
      '{{.Id}} {{.State.Pid}} {{index .Config.Labels "com.docker.compose.service"}}' $ids \
      2>/dev/null | cut -c1-12,65-)
    [ $running -eq 0 ] && [ -e "$out/.started" ] && break
    [ $running -eq 1 ] && touch "$out/.started"
    sleep 0.2
  done
}

project_containers() {  # project_containers PROJECT [-a] -q
  local project=$1
  shift
  "$docker_bin" ps "$@" --filter "label=com.docker.compose.project=$project"
}

rcvbuf_errors() {  # prints "<service>=<RcvbufErrors>" for every sampled container
  local dir=$1 id name
  for id in "$dir"/*; do
    [ -f "$id" ] && [ "${id%.tmp}" = "$id" ] || continue  # not a sample being written
    name=$("$docker_bin" inspect -f '{{.Name}}' "$(basename "$id")" | sed 's#^/##')
    awk -v n="$name" 'NR == 1 { for (i = 1; i <= NF; i++) k[i] = $i }
      NR == 2 { for (i = 1; i <= NF; i++) if (k[i] == "RcvbufErrors") printf "%s=%s ", n, $i }' \
      "$id"
  done
}

# compose_up PROJECT FILE-ARGS...: `up` until the recorder exits, with its exit code. With
# $kill_service set, the service is killed $kill_after_s after every node has reported its
# discovery complete: the run then starts detached and waits for the nodes, since
# --exit-code-from would stop every container as soon as the killed one exits.
compose_up() {
  local project=$1
  shift
  if [ -z "${kill_service:-}" ]; then
    docker-compose -p "$project" "$@" up --no-build --exit-code-from recorder
    return
  fi
  local nodes polls=0
  mapfile -t nodes < <(docker-compose -p "$project" "$@" config --services | grep -v '^discovery')
  docker-compose -p "$project" "$@" up --no-build -d || return
  until [ "$(docker-compose -p "$project" "$@" logs --no-color "${nodes[@]}" 2>/dev/null |
    grep -c 'discovery complete after')" -ge ${#nodes[@]} ] || [ $polls -ge 1200 ]; do
    polls=$((polls + 1))
    sleep 0.1
  done
  sleep "$kill_after_s"
  [ "$server_loss" = none ] || docker-compose -p "$project" "$@" "$server_loss" "$kill_service"
  # CLOCK_MONOTONIC, the clock of the thread samples (--sample-threads); $name is run_case's.
  /usr/bin/python3 -c 'import time; print(f"{time.monotonic():.3f}")' >"$work/$name.killed_at"
  [ "$server_loss" = none ] ||
    log "${server_loss%e}ed $kill_service ${kill_after_s} s after the nodes' discovery"
  # shellcheck disable=SC2046  # one container id per word
  "$docker_bin" wait $(docker-compose -p "$project" "$@" ps -q "${nodes[@]}") >/dev/null
  docker-compose -p "$project" "$@" logs --no-color
  local rc
  rc=$("$docker_bin" inspect -f '{{.State.ExitCode}}' \
    "$(docker-compose -p "$project" "$@" ps -q recorder)")
  [ "$server_loss" = pause ] && docker-compose -p "$project" "$@" unpause "$kill_service"
  docker-compose -p "$project" "$@" stop >/dev/null 2>&1
  return "$rc"
}

# run_case NAME PROJECT LOCKSTEP(0/1) SCENARIO [--set ...]: one compose run with its checks.
run_case() {
  local name=$1 project=$2 lockstep=$3 scenario=$4
  shift 4
  local run=$results_rel/$name files=("${compose_files[@]}") failures_before=${#failures[@]}
  export COOP_SCENARIO=$scenario COOP_RUN_NAME=$run COOP_UID=$uid COOP_GID=$gid
  if [ $# -gt 0 ] || [ -n "$containers_profile" ] || [ -n "${stats_run:-}" ]; then
    extra_arguments_file "$work/$name.extra.yml" "$@"
    files+=(-f "$work/$name.extra.yml")
  fi
  local counters=$work/$name.snmp start took rc=0
  start=$(date +%s.%N)
  sample_udp_counters "$project" "$counters" &
  local sampler=$!
  compose_up "$project" "${files[@]}" >"$work/$name.log" 2>&1 || rc=$?
  took=$(seconds_since "$start")
  # Every container has exited with `up`: the last samples hold the totals. Stop the sampler
  # rather than wait for it, since it polls for minutes when no container ever started.
  kill "$sampler" 2>/dev/null || true
  wait "$sampler" 2>/dev/null || true
  local id code summary=""
  for id in $(project_containers "$project" -a -q); do
    code=$("$docker_bin" inspect -f '{{.State.ExitCode}}' "$id")
    summary+="$("$docker_bin" inspect -f '{{.Name}}' "$id" | sed 's#^/##')=$code "
    # The servers run until they are killed or stopped.
    [ -n "${kill_service:-}" ] &&
      "$docker_bin" inspect -f '{{index .Config.Labels "com.docker.compose.service"}}' "$id" |
      grep -q '^discovery' && continue
    [ "$code" = 0 ] || fail "$name: container $id exited $code"
  done
  [ "$rc" = 0 ] || fail "$name: docker-compose up --exit-code-from recorder exited $rc"
  local rcvbuf
  rcvbuf=$(rcvbuf_errors "$counters")
  docker-compose -p "$project" "${files[@]}" down -v >/dev/null 2>&1 || true
  local csv=$results/$name/timeseries.csv
  if [ ! -s "$csv" ]; then
    fail "$name: no $csv"; tail -30 "$work/$name.log"
  else
    [ "$(stat -c %u:%g "$csv")" = "$uid:$gid" ] ||
      fail "$name: $csv belongs to $(stat -c %u:%g "$csv"), not $uid:$gid"
    if [ "$lockstep" = 1 ]; then
      "$docker_bin" run --rm --user "$uid:$gid" -v "$repo/results:/results" coop-dds:latest \
        coop run "$scenario" "$@" --out "/results/$run.reference" --quiet >/dev/null ||
        fail "$name: coop run in the image failed"
      cmp -s "$csv" "$results/$name.reference/timeseries.csv" ||
        fail "$name: time series differs from coop run"
    fi
  fi
  log "$(printf 'run %-22s %6s s  exit codes: %s up: %s  rows: %s  RcvbufErrors: %s' \
    "$name" "$took" "$summary" "$rc" \
    "$([ -s "$csv" ] && echo $(($(wc -l <"$csv") - 1)) || echo 0)" "${rcvbuf:-n/a}")"
  timings+=("$(printf '%-28s %7s s' "run $name" "$took")")
  runs_done=$((runs_done + 1))
  last_run_passed=0
  if [ ${#failures[@]} -eq "$failures_before" ]; then
    runs_passed=$((runs_passed + 1))
    last_run_passed=1
  fi
  unset COOP_SCENARIO COOP_RUN_NAME
}

udp=(-f docker/docker-compose.yml)
shm=(-f docker/docker-compose.shm.yml)
four=(-f docker/docker-compose.yml -f docker/docker-compose.four_arms.yml)
short=(--set timing.duration_s=2)

short_runs() {
  compose_files=("${udp[@]}")
  run_case udp_short coop-udp 1 scenarios/centralized.yaml "${short[@]}"
  compose_files=("${shm[@]}")
  run_case shm_short coop-shm 1 scenarios/centralized.yaml "${short[@]}"
  compose_files=("${four[@]}")
  run_case four_arms_short coop-four 1 scenarios/four_arms.yaml "${short[@]}"
  secure_run secure_short
  # 5 s, not 2: the first half second's late commands (the nodes' start, about 20 of them)
  # alone took a 2 s run below the 99 % target in one run of four. Its timing is printed, not
  # judged: 0.1 % of 5 s is 5 steps, which one stall of the VM spends (the namespace test's
  # short run does the same); the 35 s cases of --realtime-only judge every target.
  realtime_run udp_realtime_short udp scenarios/centralized.yaml 5 --timing-reported
}

# Lockstep over UDP with DDS Security (docker-compose.secure.yml): a security folder of this
# run's own, readable by the containers' user, every node authenticated, its samples encrypted.
secure_run() {
  local name=$1 security=$work/security
  scripts/make_security.sh --out "$security" --agents 4 >"$work/make_security.log" 2>&1 ||
    { fail "$name: scripts/make_security.sh failed ($work/make_security.log)"; return 0; }
  chown -R "$uid:$gid" "$security"
  export COOP_SECURITY_DIR=$security
  compose_files=("${udp[@]}" -f docker/docker-compose.secure.yml)
  run_case "$name" coop-secure 1 scenarios/centralized.yaml "${short[@]}"
  unset COOP_SECURITY_DIR
}

# realtime_run NAME udp|shm|ds SCENARIO SECONDS [--timing-reported]: a real-time run with
# docker-compose.realtime.yml, the nodes as root, over UDP between containers (container_udp_best_effort), over shared
# memory with host IPC (shm_best_effort), or over UDP with discovery through the two servers of
# docker-compose.discovery-server.yml (container_ds_best_effort), the first killed halfway
# through the run: no node may count another lost. Every node writes its statistics; the host reads each
# thread's policy from /proc; scripts/realtime_targets.py checks the run against the targets,
# with `coop run` of the same scenario in the image as the reference (lockstep's byte identity
# does not apply in real time).
realtime_run() {
  local name=$1 transport=$2 scenario=$3 seconds=$4 judging=${5:-} saved_uid=$uid
  local saved_gid=$gid project
  local rt_overlay=${realtime_overlay:-docker/docker-compose.realtime.yml}
  if [ "$transport" = shm ]; then
    compose_files=("${shm[@]}" -f "$rt_overlay")
    export COOP_PROFILE=shm_best_effort
    project=coop-shm
  elif [ "$transport" = ds ]; then
    compose_files=("${udp[@]}" -f docker/docker-compose.discovery-server.yml
      -f "$rt_overlay")
    export COOP_PROFILE=container_ds_best_effort
    project=coop-ds
    kill_service=discovery_server kill_after_s=$((seconds / 2))
  else
    compose_files=("${udp[@]}" -f "$rt_overlay")
    export COOP_PROFILE=container_udp_best_effort
    project=coop-udp
  fi
  export COOP_MODE=realtime
  stats_run=$results_rel/$name
  uid=0 gid=0
  mkdir -p "$results/$name"
  local thread_sampler=""
  if [ "$sample_threads" -eq 1 ]; then
    /usr/bin/python3 "$repo/tests/manual/sample_threads.py" "$work/$name.threads.csv" &
    thread_sampler=$!
  fi
  run_case "$name" "$project" 0 "$scenario" --set "timing.duration_s=$seconds"
  if [ -n "$thread_sampler" ]; then
    kill "$thread_sampler" && wait "$thread_sampler" || true
    # The samples name containers by id: their services (the policy sampler's first lines).
    local sampled
    for sampled in "$work/$name.snmp.sched"/*; do
      [ "${sampled%.tmp}" = "$sampled" ] && echo "$(basename "$sampled") $(head -1 "$sampled")"
    done >"$work/$name.services"
  fi
  uid=$saved_uid gid=$saved_gid
  unset COOP_MODE COOP_PROFILE stats_run kill_service kill_after_s
  local failures_before=${#failures[@]}
  realtime_checks "$name" "$scenario" "$seconds" "$judging"
  # run_case counted the run before these checks.
  if [ "$last_run_passed" = 1 ] && [ ${#failures[@]} -gt "$failures_before" ]; then
    runs_passed=$((runs_passed - 1))
  fi
}

# realtime_checks NAME SCENARIO SECONDS [--timing-reported]: a real-time run's checks beyond
# run_case's; with --timing-reported, lost nodes and priorities are judged, timing printed.
realtime_checks() {
  local name=$1 scenario=$2 seconds=$3 judging=${4:-}
  if grep -q "SCHED_FIFO .* refused\|mlockall failed" "$work/$name.log"; then
    fail "$name: a node was refused SCHED_FIFO or mlockall: $(grep -m1 "refused\|mlockall" "$work/$name.log")"
  fi
  [ -s "$results/$name/summary.json" ] || return 0  # run_case has failed it
  "$docker_bin" run --rm -v "$repo/results:/results" coop-dds:latest \
    coop run "$scenario" --set "timing.duration_s=$seconds" --out "/results/$results_rel/$name.reference" \
    --quiet >/dev/null || { fail "$name: coop run in the image failed"; return 0; }
  local report
  if report=$(/usr/bin/python3 scripts/realtime_targets.py $judging "$results/$name" \
      "$results/$name.reference" "$work/$name.snmp.sched" 2>&1); then
    log "$name: $report"
  else
    log "$name: $report"
    fail "$name: real-time targets missed"
  fi
}

realtime_runs() {
  local scenario transport case_name i
  for scenario in centralized decentralized; do
    for transport in udp shm ds; do
      case_name=${scenario}_$transport
      [[ ",$realtime_cases," == *",$case_name,"* ]] || continue
      for i in $(seq 1 "$repeat"); do
        realtime_run "rt_${case_name}_$i" "$transport" "scenarios/$scenario.yaml" "$realtime_seconds"
      done
    done
  done
}

# engine_latency_runs: cyclictest's worst wake-up on each CPU over 14 s, while the engine does
# one operation on an idle container 3 s in (none: the baseline), --repeat times each. The
# window reaches past the operation: a killed container's network goes seconds later.
engine_latency_runs() {
  local op i out
  for i in $(seq 1 "$repeat"); do
    for op in none pause unpause kill; do
      if [ "$op" = none ] || [ "$op" = pause ] || [ "$op" = kill ]; then
        "$docker_bin" rm -f coop-latency-idle >/dev/null 2>&1 || true
        "$docker_bin" run -d --name coop-latency-idle coop-dds:latest sleep 600 \
          >/dev/null
      fi
      out=$work/latency_${op}_$i.txt
      cyclictest -S -m -p 95 -i 500 -D 14 -q >"$out" 2>&1 &
      local probe=$!
      sleep 3
      [ "$op" = none ] || "$docker_bin" "$op" coop-latency-idle >/dev/null
      wait "$probe" || true
      log "engine latency, $op $i: worst wake-up per CPU (us): $(grep -o 'Max: *[0-9]*' "$out" |
        tr -s ' ' | cut -d' ' -f2 | tr '\n' ' ')"
    done
  done
  "$docker_bin" rm -f coop-latency-idle >/dev/null 2>&1 || true
}

all_runs() {
  if [ "$engine_latency" -eq 1 ]; then
    engine_latency_runs
    return 0
  fi
  if [ "$realtime_only" -eq 1 ]; then
    realtime_runs
    return 0
  fi
  [ "$full_only" -eq 1 ] || short_runs
  [ "$short_only" -eq 1 ] && return 0
  compose_files=("${shm[@]}")
  run_case shm_full coop-shm 1 scenarios/centralized.yaml
  local i
  for i in $(seq 1 "$repeat"); do
    compose_files=("${udp[@]}")
    run_case "udp_full_$i" coop-udp 1 scenarios/centralized.yaml
  done
}

# --- main --------------------------------------------------------------------------------------
log "load before: $(uptime)"
phase install install_packages
root_namespace_state >"$work/root_before.txt"
phase mmdebstrap make_base_tar
phase engine_start start_engine
phase import_base import_base
start_apt_proxy
phase image_build build_image
log "image sizes: $("$docker_bin" images --format '{{.Repository}}:{{.Tag}} {{.Size}}' |
  tr '\n' ' ')"
rm -rf "$results"
mkdir -p "$results"
chown "$uid:$gid" "$repo/results" "$results"
phase runs all_runs
phase engine_stop stop_engine
root_namespace_state >"$work/root_after.txt"
if ! diff -u "$work/root_before.txt" "$work/root_after.txt"; then
  fail "the root namespace changed (links, routes, rules or sysctls; diff above)"
else
  log "root namespace unchanged: $(grep -c . "$work/root_before.txt") lines compared"
fi
log "load after: $(uptime)"
printf 'test_containers: timing %s\n' "${timings[@]}"
log "runs passed: $runs_passed of $runs_done"
if [ ${#failures[@]} -gt 0 ]; then
  printf 'test_containers: failed: %s\n' "${failures[@]}"
  exit 1
fi
log "passed"
