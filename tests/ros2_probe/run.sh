#!/usr/bin/env bash
# The vehicle fed by a ROS 2 participant that knows nothing of the project (ros2_probe):
#   1. the reference: tests/launch/ros2_reference.yaml, the clocked short drive through the
#      native drivers, its sensor samples and estimates recorded;
#   2. tests/launch/ros2_vehicle.yaml (its drivers on `source: ros2`, ros2_bridge) while the
#      probe plays the recorded samples as ROS 2 drivers (FLU, ENU, ROS 2 types and QoS) with
#      hostile samples between them, and listens to the vehicle's Odometry, NavSatFix, /tf and
#      /diagnostics;
#   3. the checks: both exit 0; the samples the vehicle's drivers published equal the
#      reference's (IMU exactly, the field to 1e-15 relative: the tesla round trip; GNSS but for
#      num_sats, which NavSatFix does not carry); every estimate equal to 1e-6 relative; the probe
#      received every output type, and saw each hostile sample counted by its reason;
#   4. a ROS 2 driver that is killed: the probe at real time, SIGKILL after 6 s; the vehicle must
#      not finish quietly but end with exit 3 and the problem naming the ROS 2 input whose writer
#      vanished.
# The probe's captured payloads stay in OUT for the independent decoder (ros2_decode_foxglove).
#
# usage: run.sh FUSION_CLI ROS2_PROBE LAUNCH_DIR OUT
set -uo pipefail
fusion=$1 probe=$2 launch=$3 out=$4
work=$(mktemp -d /tmp/fusion-ros2-probe.XXXXXX)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$work"' EXIT
rm -rf "$out" && mkdir -p "$out"

# shellcheck source=../support/test_domain.sh
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_domain.sh"

fail() { echo "FAIL: $*"; exit 1; }

timeout 120 "$fusion" launch "$launch/ros2_reference.yaml" --idle 2 --duration 100 \
  --set "components.recorder.parameters.output_dir=$work" >"$work/reference.log" 2>&1 ||
  { tail -20 "$work/reference.log"; fail "the reference run"; }

timeout 150 "$fusion" launch "$launch/ros2_vehicle.yaml" --idle 2 --duration 120 \
  --set "components.recorder.parameters.output_dir=$work" >"$work/vehicle.log" 2>&1 &
vehicle=$!
timeout 140 "$probe" "$FUSION_DOMAIN_ID" "$work/reference" "$out" r2
probe_rc=$?
wait $vehicle
vehicle_rc=$?
[ $probe_rc -eq 0 ] || { tail -30 "$work/vehicle.log"; fail "the probe (exit $probe_rc)"; }
[ $vehicle_rc -eq 0 ] || { tail -30 "$work/vehicle.log"; fail "the ROS 2 vehicle (exit $vehicle_rc)"; }

# compare FILE REL_TOL [SKIP_COLUMN]: the vehicle's file against the reference's, field by field.
compare() {
  awk -F, -v tol="$2" -v skip="${3:-}" -v name="$1" '
    FNR == 1 { if (NR == 1) for (j = 1; j <= NF; ++j) col[j] = $j; next }
    NR == FNR { a[FNR] = $0; n = FNR; next }
    {
      m = FNR
      split(a[FNR], x, ",")
      for (j = 1; j <= NF; ++j) {
        if (col[j] == skip) continue
        d = x[j] - $j; if (d < 0) d = -d
        s = x[j] < 0 ? -x[j] : x[j]; t = $j < 0 ? -$j : $j; if (t > s) s = t
        r = s > 0 ? d / s : 0
        if (r > worst) { worst = r; where = col[j] " row " FNR }
      }
    }
    END {
      if (m != n) { printf "FAIL: %s: %d rows, the reference %d\n", name, m - 1, n - 1; exit 1 }
      if (worst > tol) { printf "FAIL: %s: relative difference %g at %s\n", name, worst, where; exit 1 }
      printf "%s: %d rows, largest relative difference %g (<= %g)\n", name, n - 1, worst, tol
    }' "$work/reference/$1" "$work/ros2/$1"
}
ok=0
compare imu.csv 0 || ok=1
compare mag.csv 1e-15 || ok=1
compare gnss.csv 0 num_sats || ok=1
for f in nav_local_gnss.csv nav_local_mag.csv nav_master.csv; do compare $f 1e-6 || ok=1; done
[ $ok -eq 0 ] || fail "the ROS 2 vehicle's samples or estimates differ from the reference's"
for f in odometry navsatfix tf diagnostics; do
  [ -s "$out/$f.cdr" ] && [ -s "$out/$f.json" ] || fail "no captured $f payload"
done

# 4. The ROS 2 drivers killed mid-drive.
timeout 120 "$fusion" launch "$launch/ros2_vehicle.yaml" --idle 2 --duration 100 \
  --set "components.recorder.parameters.output_dir=$work/killed" >"$work/killed.log" 2>&1 &
vehicle=$!
ROS2_PROBE_REALTIME=1 "$probe" "$FUSION_DOMAIN_ID" "$work/reference" "$work" r2 >/dev/null 2>&1 &
driver=$!
sleep 6
kill -KILL $driver
t0=$(date +%s)
wait $vehicle
rc=$?
echo "killed ROS 2 drivers: the vehicle ended $(($(date +%s) - t0)) s later with exit code $rc"
grep "problem: input" "$work/killed.log" | head -3
if [ $rc -ne 3 ] || ! grep -qE "problem: input imu <- rt/imu/data[,:].*its writer vanished" "$work/killed.log"; then
  tail -20 "$work/killed.log"
  fail "a killed ROS 2 driver did not end the vehicle with exit 3 and the problem naming its input"
fi
echo "PASS: the ROS 2-fed vehicle gave the reference's estimates; the probe received every output; a killed ROS 2 driver ended the run loudly"
