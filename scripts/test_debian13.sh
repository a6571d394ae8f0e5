#!/usr/bin/env bash
# Builds coop-dds against Fast DDS 3 and runs its tests in a Debian 13 root, from a Debian 12
# machine (or any Debian with mmdebstrap). The root is made with mmdebstrap from Debian's
# packages, using this machine's own apt mirrors, and kept between runs; it is made again when
# scripts/packages/debian-13*.txt change. Needs root (chroot, mounts).
#
#   scripts/test_debian13.sh [--root DIR] [--make-root-only] [--shell | --run CMD] [-- TEST-ARGS...]
#
# Without --shell or --run it runs scripts/test.sh inside the root, with TEST-ARGS. --run runs
# the shell command CMD there instead (in the source tree), --shell an interactive shell.
set -euo pipefail
cd "$(dirname "$0")/.."
source_dir=$(pwd)

usage() { sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; }
fail() { echo "test_debian13: error: $*" >&2; exit 1; }

root=${COOP_DEBIAN13_ROOT:-${XDG_CACHE_HOME:-$HOME/.cache}/coop-dds/debian13-root}
make_root_only=0
shell=0
run_command=
test_args=()
while [ $# -gt 0 ]; do
  case $1 in
    --root) [ $# -ge 2 ] || fail "--root needs a folder"; root=$2; shift 2 ;;
    --make-root-only) make_root_only=1; shift ;;
    --shell) shell=1; shift ;;
    --run) [ $# -ge 2 ] || fail "--run needs a command"; run_command=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    --) shift; test_args=("$@"); break ;;
    *) echo "test_debian13: error: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || fail "needs root (chroot and mounts); run it with sudo"

lists=(scripts/packages/debian-13.txt scripts/packages/debian-13-test.txt)
packages() { grep -h -v -E '^[[:space:]]*(#|$)' "${lists[@]}"; }
stamp_of_lists() { cat "${lists[@]}" | sha256sum | cut -d' ' -f1; }

. scripts/apt_sources.sh

make_root() {
  local want
  want=$(stamp_of_lists)
  if [ -f "$root/.coop-packages" ] && [ "$(cat "$root/.coop-packages")" = "$want" ]; then
    echo "test_debian13: reusing the root $root"
    return 0
  fi
  command -v mmdebstrap >/dev/null || {
    echo "test_debian13: installing mmdebstrap"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends mmdebstrap \
      >/dev/null
  }
  local sources
  mapfile -t sources < <(suite_sources trixie)
  [ ${#sources[@]} -gt 0 ] || fail "no Debian archive found in this machine's apt sources"
  echo "test_debian13: making the Debian 13 root in $root (several minutes)"
  rm -rf "$root.partial"
  mkdir -p "$(dirname "$root")"
  local include
  include=$(packages | paste -sd, -)
  mmdebstrap --variant=apt --quiet --include="$include" trixie "$root.partial" \
    "${sources[@]}"
  echo "$want" >"$root.partial/.coop-packages"
  rm -rf "$root"
  mv "$root.partial" "$root"
}

make_root
[ $make_root_only -eq 1 ] && exit 0

# Runs "$@" in the root, in a mount namespace of its own (every mount goes when it ends): /proc,
# /sys, /dev, a private /dev/shm and /tmp, and the source tree at the same path as here. The
# root keeps its own build/ and build-fuzz/ (bound over the source tree's), so the native
# build stays as it is.
# The root's build folders are kept per source tree (a checkout elsewhere gets its own).
builds="var/cache/coop-dds/$(printf '%s' "$source_dir" | sha256sum | cut -c1-12)"
in_root() {
  mkdir -p "$root/$builds/build" "$root/$builds/build-fuzz" "$source_dir/build" \
    "$source_dir/build-fuzz"
  unshare --mount --propagation private -- /bin/bash -euc '
    root=$1 src=$2 builds=$3; shift 3
    # The root a mount point of its own: ip netns exec remounts / (--make-rslave), which a
    # plain folder refuses.
    mount --bind "$root" "$root"
    mount -t proc proc "$root/proc"
    mount -t sysfs sysfs "$root/sys"
    mount --rbind /dev "$root/dev"
    mount -t tmpfs -o mode=1777 tmpfs "$root/dev/shm"
    mount -t tmpfs -o mode=1777 tmpfs "$root/tmp"
    mkdir -p "$root$src"  # after /tmp: a source tree under /tmp has its mount point there
    mount --bind "$src" "$root$src"
    mount --bind "$root/$builds/build" "$root$src/build"
    mount --bind "$root/$builds/build-fuzz" "$root$src/build-fuzz"
    cd /
    exec chroot "$root" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM="${TERM:-dumb}" \
      PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
      /bin/bash -c "cd \"$src\" && exec \"\$@\"" bash "$@"
  ' bash "$root" "$source_dir" "$builds" "$@"
}

if [ $shell -eq 1 ]; then
  in_root bash -i
  exit $?
fi
if [ -n "$run_command" ]; then
  in_root bash -c "$run_command"
  exit $?
fi
echo "test_debian13: building and testing in the Debian 13 root ($(in_root sh -c '. /etc/os-release; echo $PRETTY_NAME'))"
in_root bash scripts/test.sh "${test_args[@]}"
