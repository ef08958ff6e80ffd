#!/usr/bin/env bash
# Two hosts in network namespaces joined by a veth pair, created and removed by this test.
# Node `source` (ticker) runs on host A, node `sink` (relay) on host B; a `fusion echo` on host B
# must see relayed samples, which can only have crossed the veth link.
# With `secure` as third argument the vehicle runs with DDS-Security (credentials made here by
# `fusion security init`): the echo on host B reads with the inspecting identity, and a
# participant there without credentials must receive nothing.
# With `faults` as third argument, an end decided by the data or a problem, across the hosts: the
# source's process stopped (SIGSTOP) for 5 s, more than the sink's --idle 2, must not end the
# sink (its input's writer is alive); then the source killed (SIGKILL): the sink must end by
# itself, with exit code 3 and a problem line naming its input whose writer vanished.
# Usage: two_hosts.sh FUSION_CLI LAUNCH_FILE [secure|faults]. Exit 77 (CTest: skipped) without
# namespace rights.
set -u
fusion=$1
launch=$2
secure=${3:-}
id=$$
ns_a=fusion_a_$id
ns_b=fusion_b_$id
veth_a=fva$((id % 100000))
veth_b=fvb$((id % 100000))
log=/tmp/fusion-two-hosts-$id
pids=()

cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  ip netns del "$ns_a" 2>/dev/null
  ip netns del "$ns_b" 2>/dev/null
  rm -rf "$log".*
}
trap cleanup EXIT

if ! ip netns add "$ns_a" 2>/dev/null; then
  echo "SKIP: cannot create network namespaces here (needs root / CAP_SYS_ADMIN and iproute2)"
  exit 77
fi
ip netns add "$ns_b" || { echo "SKIP: second namespace refused"; exit 77; }
# Creating a namespace can work where entering one cannot (a chroot, some containers): that is
# the environment, not a fault of the project.
if ! ip netns exec "$ns_a" true 2>/dev/null; then
  echo "SKIP: namespaces can be created but not entered here (ip netns exec fails: a chroot or container?)"
  exit 77
fi
if ! ip link add "$veth_a" type veth peer name "$veth_b" 2>/dev/null; then
  echo "SKIP: cannot create a veth pair here"
  exit 77
fi
ip link set "$veth_a" netns "$ns_a"
ip link set "$veth_b" netns "$ns_b"
ip -n "$ns_a" addr add 10.200.0.1/24 dev "$veth_a"
ip -n "$ns_b" addr add 10.200.0.2/24 dev "$veth_b"
for ns in "$ns_a" "$ns_b"; do ip -n "$ns" link set lo up; done
ip -n "$ns_a" link set "$veth_a" up
ip -n "$ns_b" link set "$veth_b" up

# A domain of our own (the same lock files the C++ tests use), so nothing else on this machine
# can answer.
# shellcheck source=../support/test_domain.sh
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_domain.sh"
echo "hosts: A=$ns_a (10.200.0.1) B=$ns_b (10.200.0.2), domain $FUSION_DOMAIN_ID"

sets=()
echo_creds=()
if [ "$secure" = secure ]; then
  "$fusion" security init "$launch" --out "$log.sec" >"$log.init" 2>&1 ||
    { echo "FAIL: security init"; cat "$log.init"; exit 1; }
  sets=(--set "security.directory=$log.sec")
  echo_creds=(--launch "$launch" "${sets[@]}")
fi
if [ "$secure" = faults ]; then
  ip netns exec "$ns_b" "$fusion" launch "$launch" --node sink --duration 90 --idle 2 \
    >"$log.sink" 2>&1 &
  sink=$!
  pids+=($sink)
  ip netns exec "$ns_a" "$fusion" launch "$launch" --node source --duration 90 >"$log.source" 2>&1 &
  source=$!
  pids+=($source)
  relayed() {
    ip netns exec "$ns_b" timeout 30 "$fusion" echo testcar/imu_relayed --count 5 --wait 20 2>&1 |
      grep -c 'src=relay frame=relayed'
  }
  [ "$(relayed)" -ge 5 ] || { echo "FAIL: nothing relayed"; cat "$log.sink"; exit 1; }
  # source is `ip netns exec`, which exec'd fusion: the same process.
  kill -STOP "$source"
  sleep 5
  kill -CONT "$source"
  sleep 1
  kill -0 "$sink" 2>/dev/null || { echo "FAIL: the sink ended while its input's writer was stopped"; cat "$log.sink"; exit 1; }
  [ "$(relayed)" -ge 5 ] || { echo "FAIL: nothing relayed after SIGCONT"; cat "$log.sink"; exit 1; }
  echo "stopped source: the sink waited and relays again"
  kill -KILL "$source"
  t0=$(date +%s)
  wait "$sink"
  rc=$?
  pids=()
  echo "killed source: the sink ended after $(($(date +%s) - t0)) s with exit code $rc"
  grep "problem:" "$log.sink"
  if [ $rc -ne 3 ] || ! grep -q "problem: input relay <- testcar/imu: its writer vanished" "$log.sink"; then
    echo "FAIL: expected exit code 3 and the problem line naming the input"
    cat "$log.sink"
    exit 1
  fi
  echo "PASS: a stopped source was waited for across the hosts; a killed one ended the sink with a problem"
  exit 0
fi
ip netns exec "$ns_b" "$fusion" launch "$launch" --node sink --duration 40 "${sets[@]}" \
  >"$log.sink" 2>&1 &
pids+=($!)
ip netns exec "$ns_a" "$fusion" launch "$launch" --node source --duration 40 "${sets[@]}" \
  >"$log.source" 2>&1 &
pids+=($!)

if [ "$secure" = secure ]; then
  # An outsider on host B, on the sink's loopback interface, without credentials.
  intruder=$(ip netns exec "$ns_b" timeout 30 "$fusion" echo testcar/imu_relayed --wait 8 \
    --duration 4 2>&1)
  if printf '%s\n' "$intruder" | grep -q 'src='; then
    echo "FAIL: a participant without credentials received samples of the secured vehicle"
    exit 1
  fi
  echo "outsider on host B: $(printf '%s\n' "$intruder" | tail -1)"
fi
out=$(ip netns exec "$ns_b" timeout 30 "$fusion" echo testcar/imu_relayed --count 5 --wait 20 \
  "${echo_creds[@]}" 2>&1)
n=$(printf '%s\n' "$out" | grep -c 'src=relay frame=relayed')
echo "$out" | head -2
if [ "$n" -lt 5 ]; then
  echo "FAIL: expected 5 relayed samples on host B, got $n"
  echo "--- source log"; cat "$log.source"; echo "--- sink log"; cat "$log.sink"
  exit 1
fi
# Stop both nodes; each must stop cleanly.
for p in "${pids[@]}"; do kill -TERM "$p"; done
rc=0
for p in "${pids[@]}"; do wait "$p" || rc=1; done
pids=()
grep -q "stopped cleanly" "$log.source" && grep -q "stopped cleanly" "$log.sink" || rc=1
if [ $rc -ne 0 ]; then
  echo "FAIL: a node did not stop cleanly"
  cat "$log.source" "$log.sink"
  exit 1
fi
echo "PASS: $n samples crossed from host A to host B${secure:+ (secured)}; both nodes stopped cleanly"
