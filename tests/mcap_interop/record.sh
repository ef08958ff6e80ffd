#!/usr/bin/env bash
# The default vehicle (launch_configs/demo.yaml) recorded as CSV and MCAP, then its run.mcap read
# by Foxglove's @mcap/core and compared with its CSV files (check_run.mjs): an independent reader.
# Then a recorder killed mid-run: its run.mcap reads up to its last flush. KEEP=1 keeps the work folder.
#
#   record.sh FUSION_BIN      exit 0 when every check passes
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
fusion=$1
work=$(mktemp -d /tmp/fusion-mcap-record.XXXXXX)
trap '[ -n "${KEEP:-}" ] || rm -rf "$work"' EXIT

# shellcheck source=../support/test_domain.sh
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_domain.sh"

timeout 200 "$fusion" launch "$here/../../launch_configs/demo.yaml" --idle 2 --duration 180 \
  --set components.recorder.parameters.output_dir="$work" \
  --set components.recorder.parameters.format=both >"$work/launch.log" 2>&1 ||
  { tail -20 "$work/launch.log"; echo "FAIL: the vehicle did not run to its end"; exit 1; }
node "$here/check_run.mjs" "$work/demo"

# A recorder that is killed (SIGKILL, no stop) leaves a run.mcap readable up to its last flush:
# `fusion mcap info` reads its messages and says where it is cut (exit 3).
"$fusion" launch "$here/../../launch_configs/demo.yaml" --duration 60 \
  --set components.recorder.parameters.output_dir="$work/killed" \
  --set components.recorder.parameters.format=mcap \
  --set components.imu.parameters.speed=1 --set components.mag.parameters.speed=1 \
  --set components.gnss.parameters.speed=1 >"$work/killed.log" 2>&1 &
pid=$!
sleep 6
pkill -KILL -P "$pid"  # the node process (the supervisor would stop a node cleanly)
kill -KILL "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
fastdds shm clean >/dev/null 2>&1 || true  # the killed process's segments
rc=0
"$fusion" mcap info "$work/killed/demo/run.mcap" >"$work/killed_info.log" 2>&1 || rc=$?
messages=$(awk '/^messages:/ {print $2}' "$work/killed_info.log")
[ "$rc" = 3 ] && [ "${messages:-0}" -gt 0 ] && grep -q "cut short" "$work/killed_info.log" ||
  { cat "$work/killed_info.log"; echo "FAIL: a killed recorder's run.mcap is not readable up to its cut"; exit 1; }
echo "killed recorder: run.mcap holds $messages messages up to the cut, $(grep '^problem:' "$work/killed_info.log" | cut -c1-110)"
