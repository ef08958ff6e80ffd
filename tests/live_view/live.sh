#!/usr/bin/env bash
# The live view end to end, with independent clients only (this folder's lock file): the
# README's launch_configs/demo_live.yaml, its drivers at 5x real time (300 s of data in 60 s),
# with a second live_view that needs a token and takes 2 clients. While it runs, at once:
#   client.mjs     Foxglove's @foxglove/ws-protocol client: serverInfo, every topic advertised
#                  with a schema that parses, subscribe, decode (rosmsg2-serialization), then
#                  unsubscribe and nothing more; check_rows.mjs: the values equal the run's CSV
#   dashboard.mjs  the page in Debian's Chromium (puppeteer-core): counts, pixels, a screenshot
#                  kept in $ARTEFACTS (default: the build's test-artefacts/)
#   stalled.mjs    a client subscribed to everything that never reads, for 30 s
#   bad.mjs        hostile clients, then a new one still served
# Afterwards the filters' estimates must be byte-identical to demo.yaml's without any live view
# (nav_now's are not compared: in real time it applies a fused estimate when it arrives, in a
# data-paced replay at a fixed data lag, by design).
#
#   live.sh FUSION_BIN [ARTEFACTS]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$here/../..
fusion=$1
artefacts=${2:-$PWD/test-artefacts}
mkdir -p "$artefacts"
work=$(mktemp -d /tmp/fusion-live.XXXXXX)
vehicle=""
cleanup() {
  [ -n "$vehicle" ] && kill "$vehicle" 2>/dev/null || true
  [ -n "${KEEP:-}" ] || rm -rf "$work"
}
trap cleanup EXIT
# shellcheck source=../support/test_domain.sh
source "$here/../support/test_domain.sh"
fail() { echo "FAIL: $*"; exit 1; }
[ -d "$here/node_modules/@foxglove/ws-protocol" ] ||
  fail "the test clients are not installed: (cd tests/live_view && npm ci), or scripts/dev test"
port=$((20000 + FUSION_DOMAIN_ID * 4))
port2=$((port + 1))
token=t0k3n-$RANDOM$RANDOM

# 1. The reference: the same vehicle without a live view, as fast as it goes.
timeout 200 "$fusion" launch "$root/launch_configs/demo.yaml" --idle 2 --duration 180 \
  --set components.recorder.parameters.output_dir="$work" \
  --set components.recorder.parameters.run_name=ref >"$work/ref.log" 2>&1 ||
  { tail -20 "$work/ref.log"; fail "the reference run did not run to its end"; }

# 2. The watched vehicle.
speeds=()
for d in imu mag gnss; do speeds+=(--set "components.$d.parameters.speed=5"); done
"$fusion" launch "$root/launch_configs/demo_live.yaml" --idle 2 --duration 150 "${speeds[@]}" \
  --set components.recorder.parameters.output_dir="$work" \
  --set components.recorder.parameters.run_name=live \
  --set components.live.parameters.port=$port \
  --set "components.live2={type: live_view, parameters: {port: $port2, token: $token, max_clients: 2}}" \
  --set "nodes.vehicle.components=[imu, mag, gnss, sync, local_gnss, local_mag, master, centralized, now, recorder, live, live2]" \
  >"$work/live.log" 2>&1 &
vehicle=$!
for _ in $(seq 1 300); do
  grep -q "live view: dashboard http://127.0.0.1:$port/" "$work/live.log" && break
  kill -0 "$vehicle" 2>/dev/null || { tail -20 "$work/live.log"; fail "the vehicle ended before serving"; }
  sleep 0.1
done
grep -q "live view: dashboard http://127.0.0.1:$port/" "$work/live.log" ||
  { tail -20 "$work/live.log"; fail "fusion launch printed no URL"; }
echo "vehicle up: $(grep -o "live view: dashboard http://127.0.0.1:$port/.*" "$work/live.log")"
# The process that serves (fusion launch's node process) for its memory.
server_pid=$(ss -ltnpH "sport = :$port" | grep -o 'pid=[0-9]*' | head -1 | cut -d= -f2)
[ -n "$server_pid" ] || fail "no process listens on $port"

topics=(/demo/imu /demo/mag /demo/gnss /demo/gnss_raw /demo/sync /demo/local_gnss/nav
        /demo/local_mag/nav /demo/centralized/nav /demo/master/nav /demo/now/nav
        /demo/local_gnss/health /demo/master/health /demo/master/heartbeat /demo/imu/heartbeat
        /ros/demo/imu /ros/demo/mag /ros/demo/gnss /ros/demo/gnss/velocity /ros/demo/master/nav
        /live/dashboard /live/tracks /live/client)
cd "$here"
node client.mjs "ws://127.0.0.1:$port" "$work/decoded.json" 8 "${topics[@]}" >"$work/client.out" 2>&1 &
c1=$!
node dashboard.mjs "http://127.0.0.1:$port/" "$artefacts/live_view_dashboard.png" >"$work/dashboard.out" 2>&1 &
c2=$!
node stalled.mjs "ws://127.0.0.1:$port" 30 "$server_pid" $((8192 * 1024 + 65536)) "$work/stalled.json" \
  >"$work/stalled.out" 2>&1 &
c3=$!
node bad.mjs "ws://127.0.0.1:$port" "ws://127.0.0.1:$port2?token=$token" "$token" 2 >"$work/bad.out" 2>&1 &
c4=$!
status=0
for c in "client:$c1" "dashboard:$c2" "stalled:$c3" "bad:$c4"; do
  if wait "${c#*:}"; then
    sed "s/^/${c%%:*}: /" "$work/${c%%:*}.out"
  else
    sed "s/^/${c%%:*}: /" "$work/${c%%:*}.out"
    echo "FAIL: the ${c%%:*} client"
    status=1
  fi
done
[ $status -eq 0 ] || exit 1

# 3. The vehicle runs to its end, its exit 0.
rc=0
wait "$vehicle" || rc=$?
vehicle=""
grep -E "WARN|ERROR|problem" "$work/live.log" | grep -v "listens on" | head -20 || true
[ $rc -eq 0 ] || { tail -20 "$work/live.log"; fail "the watched vehicle exited $rc"; }
grep -o "live.*client_frames_dropped[^,]*" "$work/live.log" | tail -1 || true
node check_rows.mjs "$work/decoded.json" "$work/live"
n=0
for e in local_gnss local_mag master centralized; do
  cmp -s "$work/ref/nav_$e.csv" "$work/live/nav_$e.csv" ||
    fail "nav_$e.csv of the watched vehicle differs from the run without a live view"
  n=$((n + 1))
done
echo "estimates: $n files byte-identical to the run without a live view (stalled and hostile clients included)"
echo "PASS"
