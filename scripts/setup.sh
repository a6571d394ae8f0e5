#!/usr/bin/env bash
# Installs the Debian packages coop-dds needs, only those missing: the list of this machine's
# Debian release (scripts/packages/debian-<N>.txt; Debian 12 has Fast DDS 2.9, Debian 13 Fast
# DDS 3.1), read from /etc/os-release. Sourced or run by the other scripts; safe to run again.
#
#   scripts/setup.sh [--test] [PACKAGE...]
#
# --test adds the test command's own list (debian-<N>-test.txt: the fuzzing compiler); further
# package names are installed too.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

with_test=0
extra=()
for a in "$@"; do
  case $a in
    --test) with_test=1 ;;
    -*) echo "setup: error: unknown option '$a' (usage: scripts/setup.sh [--test] [PACKAGE...])" >&2
        exit 2 ;;
    *) extra+=("$a") ;;
  esac
done

# shellcheck disable=SC1091
. /etc/os-release
if [ "${ID:-}" != debian ] || [ ! -f "$here/packages/debian-${VERSION_ID:-none}.txt" ]; then
  supported=$(cd "$here/packages" && ls debian-*.txt | grep -v -- -test | sed 's/debian-\(.*\)\.txt/\1/' | paste -sd' ')
  echo "setup: error: ${PRETTY_NAME:-this system} is not supported: coop-dds installs its" \
       "packages on Debian ${supported// / or } (/etc/os-release says ID=${ID:-?}" \
       "VERSION_ID=${VERSION_ID:-?})" >&2
  exit 1
fi
lists=("$here/packages/debian-$VERSION_ID.txt")
[ $with_test -eq 1 ] && lists+=("$here/packages/debian-$VERSION_ID-test.txt")
mapfile -t packages < <(grep -h -v -E '^[[:space:]]*(#|$)' "${lists[@]}")
packages+=("${extra[@]}")

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]} (Debian $VERSION_ID)"
  if [ "$(id -u)" -eq 0 ]; then
    sudo_cmd=()
  elif command -v sudo >/dev/null 2>&1; then
    sudo_cmd=(sudo)
  else
    echo "setup: missing packages (${missing[*]}) and not root; install them or run as root" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  echo "setup: done"
fi
