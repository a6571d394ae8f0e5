#!/usr/bin/env bash
# Does a Fast DDS version still need the 2.9.1 workarounds? (docs/fastdds_versions.md,
# "The 2.9.1 workarounds on 3.1.2"). Four probes, each beside its load, as root:
#
#   tests/manual/workarounds_on_3.sh handshake [N]   the secure five-process lockstep test
#        beside stress-ng --cpu 2, N times (22): passes, and how many handshakes stalled and
#        were started over (the note "starting over with a new participant"); the tree as it is
#   tests/manual/workarounds_on_3.sh volatile [N]    FakePeers' refusal test over UDP beside
#        stress-ng --cpu 2, N times (150), with every reliable writer volatile: passes and hangs
#   tests/manual/workarounds_on_3.sh inprocess [N]   N (40) in-process real-time runs of the
#        decentralized case with the liveliness lease on: passes, hangs (60 s) and failures
#   tests/manual/workarounds_on_3.sh removal [N]     DiscoveryWait's two tests (several
#        participants of one process, made and deleted in turn) N times (150) each, the two in
#        parallel beside stress-ng --cpu 2: segfaults (the intraprocess pointer to a deleted
#        participant's reader) and other failures; the tree as it is, so a commit before the
#        removal wait (compat::kLocalReaderOutlivedByItsProxies) shows the defect
#
# volatile and inprocess need a scratch build with tests/manual/workarounds_off.patch applied
# (git apply; it adds the environment switches COOP_EXP_VOLATILE, COOP_EXP_INPROCESS_LEASE and,
# for tests/manual/node_cost.sh, COOP_EXP_NO_LEASE, and changes nothing without them); never
# commit it. In the Debian 13 root:
#   scripts/test_debian13.sh --run "tests/manual/workarounds_on_3.sh handshake"
set -euo pipefail
cd "$(dirname "$0")/../.."
probe=${1:?usage: workarounds_on_3.sh handshake|volatile|inprocess|removal [N]}
out=$(mktemp -d "${TMPDIR:-/tmp}/workarounds.XXXXXX")
pass=0; fail=0; hang=0; restarts=0
stress() { stress-ng --cpu 2 --timeout 3600 >/dev/null 2>&1 & stress_pid=$!; }
unstress() { kill "$stress_pid"; wait "$stress_pid" 2>/dev/null || true; }
count() {  # count RC: a pass, a hang (timeout's 124) or a failure
  case $1 in 0) pass=$((pass + 1)) ;; 124) hang=$((hang + 1)) ;; *) fail=$((fail + 1)) ;; esac
}
case $probe in
  handshake)
    n=${2:-22}; stress
    for i in $(seq 1 "$n"); do
      rc=0
      ctest --test-dir build -R 'DelayedChainIsBitIdenticalToTheInProcessRun/secure' -V \
        --timeout 400 >"$out/$i.log" 2>&1 || rc=$?
      count $rc
      restarts=$((restarts + $(grep -c "starting over" "$out/$i.log" || true)))
    done
    unstress
    echo "handshake: $pass passed, $fail failed of $n; $restarts handshakes started over" ;;
  volatile)
    n=${2:-150}; stress
    for i in $(seq 1 "$n"); do
      rc=0
      COOP_EXP_VOLATILE=1 timeout 60 build/tests/runtime/test_fake_peers \
        --gtest_filter='*TheSimulatorRefuses*udp*' >"$out/$i.log" 2>&1 || rc=$?
      count $rc
    done
    unstress
    echo "volatile: $pass passed, $hang hung, $fail failed of $n" ;;
  inprocess)
    n=${2:-40}
    for i in $(seq 1 "$n"); do
      rc=0
      COOP_EXP_INPROCESS_LEASE=1 timeout 60 build/src/programs/coop launch \
        scenarios/decentralized.yaml --in-process --mode realtime --domain 230 \
        --set timing.duration_s=2 --out "$out/run_$i" >"$out/$i.log" 2>&1 || rc=$?
      count $rc
    done
    echo "inprocess: $pass passed, $hang hung, $fail failed of $n" ;;
  removal)
    n=${2:-150}; stress
    segfaults=0
    for test in 'AWriterWaitsForItsNodesReadersNotForAListenerOutsideTheRun/udp_reliable' \
                'AReaderWaitsForItsNodesWriterNotForAWriterOutsideTheRun/reliable'; do
      (for i in $(seq 1 "$n"); do
         rc=0
         timeout 60 build/tests/runtime/test_discovery_wait \
           --gtest_filter="Transports/DiscoveryWait.$test" >"$out/${test%%/*}_$i.log" 2>&1 || rc=$?
         echo "$rc"
       done >"$out/${test%%/*}.rc") &
    done
    wait $(jobs -p | grep -v "^$stress_pid\$")
    unstress
    for rc in $(cat "$out"/*.rc); do
      if [ "$rc" = 139 ]; then segfaults=$((segfaults + 1)); else count "$rc"; fi
    done
    echo "removal: $pass passed, $segfaults segfaulted, $fail failed of $((2 * n))" ;;
  *) echo "workarounds_on_3: error: unknown probe '$probe' (handshake, volatile, inprocess or removal)" >&2
     exit 2 ;;
esac
echo "logs in $out"
