# Sourced by the scripts that make a Debian root or image from this machine's own apt mirrors
# (test_debian13.sh, test_containers.sh): the mirrors are read, never written into the repo.

# The files of the machine's apt sources (one-line and deb822 styles).
apt_source_files() {
  local f
  [ -s /etc/apt/sources.list ] && echo /etc/apt/sources.list
  for f in /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] && echo "$f"
  done
  return 0
}

# Every archive URI those files name, once.
apt_uris() {
  apt_source_files | xargs -r cat | sed -n -E \
    -e 's/^[[:space:]]*URIs:[[:space:]]*//p' \
    -e 's/^[[:space:]]*deb(-src)?[[:space:]]+(\[[^]]*\][[:space:]]+)?([^[:space:]]+).*/\3/p' |
    tr ' ' '\n' | grep -E '^[a-z+]+://' | sort -u
}

# The host names of those URIs.
apt_hosts() {
  apt_uris | sed -n -E 's#^[a-z+]+://([^/:]+).*#\1#p' | sort -u
}

# One Debian release's suites on those mirrors, as one-line sources for mmdebstrap: the
# archive's SUITE and SUITE-updates, the security archive's SUITE-security.
#   suite_sources bookworm|trixie
suite_sources() {
  local suite=$1 uri
  for uri in $(apt_uris); do
    case $uri in
      *debian-security*) echo "deb $uri $suite-security main" ;;
      */debian|*/debian/) echo "deb $uri $suite main"; echo "deb $uri $suite-updates main" ;;
    esac
  done
}
