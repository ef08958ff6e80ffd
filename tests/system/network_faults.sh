#!/usr/bin/env bash
# Network faults on a federated vehicle spread over four hosts (network namespaces joined by a
# bridge in a fifth, all created and removed by this script; nothing leaves them):
#   sensors + synchronizer 10.201.0.1, local_gnss 10.201.0.2, local_mag 10.201.0.3,
#   master + recorder 10.201.0.4 (tests/launch/federated_hosts.yaml, 150 s of data at real time).
# While the vehicle drives, in data time:
#   25-55 s   10 % of the packets in and out of local_mag's host dropped (nftables)
#   65-75 s   local_gnss's host cut off (its link down, then up)
#   90-95 s   the master's process stopped (SIGSTOP, then SIGCONT)
#   112 s     the sensors node killed (SIGKILL) and restarted 1 s later with --rejoin: its
#             drivers resume at the vehicle's data time, as real sensors' clocks would
# Checked: no node crashes and every node ends cleanly (exit 0, no lasting problem); the master
# fuses both locals outside the faults, goes on with local_mag alone while local_gnss is cut off
# (naming it) and fuses it again after; every estimator stays within its consistency bound
# (fusion evaluate); the memory of every node stays bounded while a peer is gone. Reported: each
# fault's effect and recovery time, the nodes' peak memory.
# Usage: network_faults.sh FUSION_CLI LAUNCH_FILE. Exit 77 (CTest: skipped) without namespace or
# nftables rights.
set -u
fusion=$1
launch=$2
id=$$
sw=fusion_sw_$id
hosts=(sensors gnss_filter mag_filter master)
out=/tmp/fusion-netfaults-$id
pids=()

ns() { echo "fusion_h$1_$id"; }
cleanup() {
  for p in "${pids[@]}"; do kill -CONT "$p" 2>/dev/null; kill -TERM "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null; done
  for i in 1 2 3 4; do ip netns del "$(ns $i)" 2>/dev/null; done
  ip netns del "$sw" 2>/dev/null
  [ "${keep:-0}" = 1 ] || rm -rf "$out"
}
trap cleanup EXIT
skip() { echo "SKIP: $*"; exit 77; }
fail() {
  echo "FAIL: $*"
  keep=1
  for n in "${hosts[@]}"; do echo "--- $n (last lines)"; tail -15 "$out/$n.log"; done
  echo "(run folder kept: $out)"
  exit 1
}

ip netns add "$sw" 2>/dev/null || skip "cannot create network namespaces here (needs root / CAP_SYS_ADMIN)"
ip netns exec "$sw" true 2>/dev/null || skip "namespaces can be created but not entered here"
ip -n "$sw" link add br0 type bridge 2>/dev/null || skip "cannot create a bridge"
ip -n "$sw" link set br0 up
for i in 1 2 3 4; do
  ip netns add "$(ns $i)" || skip "namespace refused"
  ip link add "fnh$i$((id % 10000))" type veth peer name "fns$i$((id % 10000))" 2>/dev/null ||
    skip "cannot create a veth pair here"
  ip link set "fnh$i$((id % 10000))" netns "$(ns $i)"
  ip link set "fns$i$((id % 10000))" netns "$sw"
  ip -n "$sw" link set "fns$i$((id % 10000))" master br0 up
  ip -n "$(ns $i)" addr add "10.201.0.$i/24" dev "fnh$i$((id % 10000))"
  ip -n "$(ns $i)" link set lo up
  ip -n "$(ns $i)" link set "fnh$i$((id % 10000))" up
done
command -v nft >/dev/null || skip "nft (Debian package nftables) is not installed"
ip netns exec "$(ns 3)" nft add table inet fusion_loss 2>/dev/null || skip "nftables refused in a namespace"

# shellcheck source=../support/test_domain.sh
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_domain.sh"
mkdir -p "$out"
echo "hosts: $(ns 1)..$(ns 4) on 10.201.0.1-4 behind a bridge in $sw; domain $FUSION_DOMAIN_ID"

# The master first, the sensors last: everything is matched when the data starts.
order=(master mag_filter gnss_filter sensors)
declare -A pid_of
for n in "${order[@]}"; do
  case $n in sensors) i=1 ;; gnss_filter) i=2 ;; mag_filter) i=3 ;; master) i=4 ;; esac
  ip netns exec "$(ns $i)" "$fusion" launch "$launch" --node "$n" --duration 260 --idle 20 \
    --set "components.recorder.parameters.output_dir=$out" >"$out/$n.log" 2>&1 &
  pid_of[$n]=$!
  pids+=($!)
  sleep 0.5
done
t_start=$(date +%s.%N)
nav=$out/fed/nav_master.csv

# Memory of every node, once a second: "wall_s node rss_kB".
(
  while :; do
    now=$(date +%s.%N)
    for n in "${hosts[@]}"; do
      kb=$(awk '/VmRSS/ {print $2}' "/proc/${pid_of[$n]}/status" 2>/dev/null) || kb=
      [ -n "$kb" ] && awk -v a="$now" -v b="$t_start" -v n="$n" -v kb="$kb" \
        'BEGIN { printf "%.1f %s %s\n", a - b, n, kb }'
    done
    sleep 1
  done
) >"$out/rss.txt" 2>/dev/null &
sampler=$!
pids+=($sampler)

# The data time the master has published up to (its recorded estimates), in whole seconds.
data_t() {
  [ -s "$nav" ] || { echo 0; return; }
  tail -1 "$nav" | awk -F, '{ t = $1 / 1e9; printf "%d", (t > 0 ? t : 0) }'
}
wait_data() {
  local until=$(($(date +%s) + 240))
  while [ "$(data_t)" -lt "$1" ]; do
    [ "$(date +%s)" -gt "$until" ] && fail "the master's estimates did not reach t = $1 s"
    for n in "${hosts[@]}"; do kill -0 "${pid_of[$n]}" 2>/dev/null || fail "node $n ended early"; done
    sleep 0.2
  done
}
wall() { awk -v a="$(date +%s.%N)" -v b="$t_start" 'BEGIN { printf "%.2f", a - b }'; }

wait_data 25
echo "t = $(data_t) s: 10 % packet loss on local_mag's host (in and out)"
ip netns exec "$(ns 3)" nft -f - <<'NFT'
table inet fusion_loss {
  chain in { type filter hook input priority 0; iif "lo" accept; numgen random mod 10 == 0 drop; }
  chain out { type filter hook output priority 0; oif "lo" accept; numgen random mod 10 == 0 drop; }
}
NFT
wait_data 55
ip netns exec "$(ns 3)" nft delete table inet fusion_loss
echo "t = $(data_t) s: loss off"

wait_data 65
part_wall=$(wall)
echo "t = $(data_t) s: local_gnss's host cut off"
ip -n "$sw" link set "fns2$((id % 10000))" down
sleep 10
ip -n "$sw" link set "fns2$((id % 10000))" up
part_end_wall=$(wall)
echo "t = $(data_t) s: local_gnss's host back"

wait_data 90
echo "t = $(data_t) s: master stopped (SIGSTOP) for 5 s"
kill -STOP "${pid_of[master]}"
sleep 5
t_cont=$(date +%s.%N)
behind=$(data_t)
kill -CONT "${pid_of[master]}"
# Caught up: its estimates reach the data time of the moment it resumed (5 s later than where it
# stopped) plus what passed since.
target=$((behind + 5))
until=$(($(date +%s) + 60))
while [ "$(data_t)" -lt "$target" ]; do
  [ "$(date +%s)" -gt "$until" ] && fail "the master did not catch up within 60 s of SIGCONT"
  sleep 0.05
done
catchup=$(awk -v a="$(date +%s.%N)" -v b="$t_cont" 'BEGIN { printf "%.2f", a - b }')
echo "t = $(data_t) s: master resumed and caught up in $(printf '%.2f' "$catchup") s of wall time"

wait_data 112
echo "t = $(data_t) s: sensors node killed (SIGKILL), restarted 1 s later with --rejoin"
kill -KILL "${pid_of[sensors]}"
wait "${pid_of[sensors]}" 2>/dev/null
sleep 1
ip netns exec "$(ns 1)" "$fusion" launch "$launch" --node sensors --rejoin --duration 200 \
  --idle 20 --set "components.recorder.parameters.output_dir=$out" >"$out/sensors2.log" 2>&1 &
pid_of[sensors]=$!
pids+=($!)
restart_t=$(data_t)

# The end of the data, then every node finishes by itself (--idle).
rc=0
for n in "${order[@]}"; do
  if ! wait "${pid_of[$n]}"; then
    echo "node $n exited non-zero"
    rc=1
  fi
done
kill "$sampler" 2>/dev/null
wait "$sampler" 2>/dev/null
pids=()
[ $rc -eq 0 ] || fail "a node did not end cleanly"
for n in gnss_filter mag_filter master sensors2; do
  grep -q "stopped cleanly" "$out/$n.log" || fail "node $n did not stop cleanly"
done
resumed=$(grep -o "imu: rejoining the running vehicle at t = [0-9.]*" "$out/sensors2.log" |
  awk '{print $NF}')
[ -n "$resumed" ] || fail "the restarted sensors node did not resume at the vehicle's time"

# The master's decisions, from its health (t_ns, status: 0 every local fused, 1 some not).
health=$out/fed/health_master.csv
[ -s "$health" ] || fail "no master health recorded"
status_between() {  # count of grid times in [a, b) with status 0, and all
  awk -F, -v a="$1" -v b="$2" 'NR > 1 { t = $1 / 1e9; if (t >= a && t < b) { n++; if ($2 == 0) ok++ } }
    END { printf "%d %d", ok, n }' "$health"
}
first_ok_after() {
  awk -F, -v a="$1" 'NR > 1 && $1 / 1e9 >= a && $2 == 0 { printf "%.1f", $1 / 1e9 - a; exit }' "$health"
}
read -r ok_before n_before <<<"$(status_between 15 25)"
read -r ok_loss n_loss <<<"$(status_between 25 55)"
read -r ok_part n_part <<<"$(status_between 65 75)"
read -r ok_after n_after <<<"$(status_between 125 150)"
read -r ok_restart n_restart <<<"$(status_between 112 125)"
echo
echo "| fault | grid times with both locals fused | recovery |"
echo "|---|---|---|"
echo "| none (15-25 s) | $ok_before of $n_before | - |"
echo "| 10 % loss, local_mag's host (25-55 s) | $ok_loss of $n_loss | $(first_ok_after 55) s after it ended |"
echo "| local_gnss's host cut off 10 s (65-75 s) | $ok_part of $n_part | fused again $(first_ok_after 75) s (data) after the link came back |"
echo "| master stopped 5 s (90-95 s) | - | caught up $(printf '%.2f' "$catchup") s (wall) after SIGCONT |"
echo "| sensors node killed and restarted (--rejoin) at ${restart_t} s; it resumed at ${resumed} s | $ok_restart of $n_restart (112-125 s) | both fused again $(first_ok_after "$restart_t") s (data) after the restart |"
echo "| none (125-150 s) | $ok_after of $n_after | - |"
m=$out/master.log
grep -E "taken as dead|sending again|fused again|isolated|re-admitted" "$m" "$out/gnss_filter.log" "$out/mag_filter.log" | sed 's/^[^]]*] /  master: /' | head -12

# Peak memory and its growth while local_gnss's host was cut off.
echo
awk -v a="$part_wall" -v b="$part_end_wall" '
  { if (!($2 in peak) || $3 > peak[$2]) peak[$2] = $3
    if ($1 < a) before[$2] = $3
    if ($1 >= a && $1 <= b + 2 && $3 > during[$2]) during[$2] = $3 }
  END { for (n in peak) printf "memory %-12s peak %6.1f MB, during the cut-off +%5.1f MB\n", n,
        peak[n] / 1024, (during[n] - before[n]) / 1024 }' "$out/rss.txt" | sort

# Checks.
[ "$ok_before" -eq "$n_before" ] && [ "$n_before" -ge 8 ] || fail "both locals not fused before the faults"
[ "$ok_after" -eq "$n_after" ] && [ "$n_after" -ge 22 ] || fail "both locals not fused after the faults"
[ "$ok_loss" -ge $((n_loss * 9 / 10)) ] || fail "10 % loss on local_mag's link cost more than 10 % of the fused epochs"
grep -q "local_gnss taken as dead" "$m" || fail "the master did not name local_gnss while its host was cut off"
grep -q "local_mag taken as dead: nothing received" "$m" && fail "the master took local_mag as dead while it was fine (it was local_gnss's host that was cut)"
[ -n "$(first_ok_after 75)" ] || fail "local_gnss was not fused again after its host came back"
growth=$(awk -v a="$part_wall" -v b="$part_end_wall" '
  { if ($1 < a) before[$2] = $3; if ($1 >= a && $1 <= b + 2 && $3 - before[$2] > g) g = $3 - before[$2] }
  END { printf "%d", g / 1024 }' "$out/rss.txt")
[ "$growth" -lt 64 ] || fail "a node's memory grew by $growth MB while a peer was cut off"
ev=$("$fusion" evaluate "$out/fed" --skip 15 2>&1) || fail "fusion evaluate failed: $ev"
echo "$ev" | head -6
echo "$ev" | awk '
  $1 == "master" || $1 == "local_gnss" || $1 == "local_mag" {
    if ($3 + 0 > 3.0) { print "FAIL: " $1 " horizontal RMSE " $3 " m > 3 m"; bad = 1 }
    if ($8 + 0 > 12.0) { print "FAIL: " $1 " NEES " $8 " > 12"; bad = 1 }
    seen++ }
  END { if (seen != 3) { print "FAIL: " seen " of 3 estimators scored"; bad = 1 }; exit bad }' ||
  fail "an estimator outside its bound"
echo "PASS: the vehicle rode out loss, a cut-off local host and a stopped master"
