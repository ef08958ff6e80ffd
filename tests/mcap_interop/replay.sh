#!/usr/bin/env bash
# MCAP replay against the CSV replay of the same samples, through one launch file
# (tests/launch/replay_run.yaml):
#   1. the default vehicle records a run as CSV and run.mcap (format both);
#   2. its CSV files replay (source replay): the reference estimates;
#   3. its run.mcap replays (source mcap, the project's own types): the same estimates, byte for
#      byte (record -> replay);
#   4. Foxglove's @mcap/core writes the run's samples as `ros2 bag record` would on a robot
#      (write_bag.mjs: sensor_msgs Imu, MagneticField, NavSatFix, TwistWithCovarianceStamped, FLU
#      and ENU), zstd chunks with indexes, and again unchunked without index or summary; each
#      replays (source mcap, topics /imu/data, /imu/mag, /fix + velocity_topic /fix_velocity)
#      to the same estimates: byte for byte from the IMU and GNSS (FLU, ENU: sign flips and
#      swaps), within 1e-8 of each column's range where the magnetometer is fused (tesla is
#      microtesla * 1e-6, which does not always come back to the same double).
#
#   replay.sh FUSION_BIN      exit 0 when every estimate file is identical
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
fusion=$1
launch=$here/../launch/replay_run.yaml
work=$(mktemp -d /tmp/fusion-mcap-replay.XXXXXX)
trap '[ -n "${KEEP:-}" ] || rm -rf "$work"' EXIT

# shellcheck source=../support/test_domain.sh
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_domain.sh"

fail() { echo "FAIL: $*"; exit 1; }
run() {  # NAME ARGS...: the launch, its output in $work/NAME
  local name=$1
  shift
  timeout 200 "$fusion" launch "$@" --idle 2 --duration 180 \
    --set components.recorder.parameters.output_dir="$work" \
    --set components.recorder.parameters.run_name="$name" >"$work/$name.log" 2>&1 ||
    { tail -20 "$work/$name.log"; fail "$name: the vehicle did not run to its end"; }
}
sensors() {  # SOURCE FILE IMU MAG GNSS [VELOCITY]: --set arguments for the three drivers
  local s=$1 f=$2
  echo "--set components.imu.parameters.source=$s --set components.imu.parameters.file=$f"
  echo "--set components.mag.parameters.source=$s --set components.mag.parameters.file=$f"
  echo "--set components.gnss.parameters.source=$s --set components.gnss.parameters.file=$f"
  [ -n "${3:-}" ] && echo "--set components.imu.parameters.topic=$3 --set components.mag.parameters.topic=$4 --set components.gnss.parameters.topic=$5"
  [ -n "${6:-}" ] && echo "--set components.gnss.parameters.velocity_topic=$6"
  return 0
}
same() {  # NAME [CLOSE...]: its estimates equal the CSV replay's; CLOSE ones within 1e-8
  local name=$1 n=0
  shift
  for f in "$work"/csv/nav_*.csv; do
    local e=${f##*/nav_}
    e=${e%.csv}
    if [[ " $* " == *" $e "* ]]; then
      node "$here/compare_nav.mjs" "$f" "$work/$name/nav_$e.csv" 1e-8 >/dev/null ||
        fail "$name: nav_$e.csv is not the CSV replay's"
      echo "$name: nav_$e.csv within 1e-8 of each column's range (a magnetometer in tesla)"
    else
      cmp -s "$f" "$work/$name/nav_$e.csv" || fail "$name: nav_$e.csv differs from the CSV replay's"
      n=$((n + 1))
    fi
  done
  echo "$name: $n estimate file(s) byte-identical to the CSV replay's"
}

run recorded "$here/../../launch_configs/demo.yaml" \
  --set components.recorder.parameters.format=both
rec=$work/recorded
# shellcheck disable=SC2046
run csv "$launch" $(sensors replay "$rec")
# shellcheck disable=SC2046
run mcap_own "$launch" $(sensors mcap "$rec/run.mcap" /demo/imu /demo/mag /demo/gnss)
same mcap_own
node "$here/write_bag.mjs" "$rec" "$work/bag.mcap" --compression zstd
node "$here/write_bag.mjs" "$rec" "$work/bag_plain.mcap" --compression none --no-chunks --no-index
for bag in bag bag_plain; do
  # shellcheck disable=SC2046
  run "$bag" "$launch" $(sensors mcap "$work/$bag.mcap" /imu/data /imu/mag /fix /fix_velocity)
  same "$bag" local_mag master  # the two that fuse the magnetometer
done
# A robot's clock: the same samples stamped in Unix time (1.75e18 ns, beyond a double's 2^53,
# off any grid), as CSV and as a bag: the bag's stamps must reach the filters exact.
mkdir -p "$work/unix"
node -e '
  const fs = require("fs");
  for (const f of ["imu.csv", "mag.csv", "gnss.csv"]) {
    const [head, ...rows] = fs.readFileSync(process.argv[1] + "/" + f, "utf8").trim().split("\n");
    const out = rows.map((r) => { const i = r.indexOf(","); return (BigInt(r.slice(0, i)) + 1752002999123456789n) + r.slice(i); });
    fs.writeFileSync(process.argv[2] + "/" + f, [head, ...out].join("\n") + "\n");
  }' "$rec" "$work/unix"
node "$here/write_bag.mjs" "$work/unix" "$work/unix_bag.mcap" --compression zstd >/dev/null
# shellcheck disable=SC2046
run unix_csv "$launch" $(sensors replay "$work/unix")
# shellcheck disable=SC2046
run unix_bag "$launch" $(sensors mcap "$work/unix_bag.mcap" /imu/data /imu/mag /fix /fix_velocity)
cmp -s "$work/unix_csv/nav_local_gnss.csv" "$work/unix_bag/nav_local_gnss.csv" ||
  fail "unix_bag: nav_local_gnss.csv differs from the CSV replay's (stamps in Unix time)"
echo "unix_bag: stamps in Unix time, nav_local_gnss.csv byte-identical to the CSV replay's ($(wc -l <"$work/unix_bag/nav_local_gnss.csv") rows)"

# A launch file switched from a table to a bag keeps the table's mapping (a tick clock's scale
# and offset, units, an MSL datum, RTKLIB's conventions): MCAP messages carry their own stamps,
# units and datum, so it changes nothing, and the driver says so.
table=(--set components.imu.parameters.time_scale=1.000291667
       --set components.imu.parameters.time_offset_s=1752002999.6556078
       --set "components.imu.parameters.units={gyro: deg/s, accel: g}"
       --set components.imu.parameters.time_unit=ms
       --set components.gnss.parameters.altitude=msl --set components.gnss.parameters.geoid_height_m=-17
       --set components.gnss.parameters.vertical_velocity=up
       --set components.gnss.parameters.rtklib_quality=true)
# shellcheck disable=SC2046
run bag_switched "$launch" $(sensors mcap "$work/bag.mcap" /imu/data /imu/mag /fix /fix_velocity) "${table[@]}"
same bag_switched local_mag master
grep -q "time_offset_s describe(s) a table file and have no effect" "$work/bag_switched.log" ||
  fail "bag_switched: the table parameters were not said to have no effect"
echo "bag_switched: $(grep -h -o 'source mcap: .*have no effect' "$work/bag_switched.log" | sort -u | head -2 | tr '\n' ';')"
grep -h "problem:" "$work"/*.log && fail "a replay ended with a problem"

# Bad files and bad topics: refused before the start, or read up to the damage and said.
bad() {  # NAME WANT_EXIT MESSAGE ARGS...: the launch exits WANT_EXIT and says MESSAGE
  local name=$1 want=$2 msg=$3 rc=0
  shift 3
  timeout 200 "$fusion" launch "$@" --idle 2 --duration 180 \
    --set components.recorder.parameters.output_dir="$work" \
    --set components.recorder.parameters.run_name="$name" >"$work/$name.log" 2>&1 || rc=$?
  [ "$rc" = "$want" ] || { tail -5 "$work/$name.log"; fail "$name: exit $rc, not $want"; }
  grep -qF "$msg" "$work/$name.log" || { tail -5 "$work/$name.log"; fail "$name: no '$msg'"; }
  echo "$name: exit $rc, says: $(grep -F "$msg" "$work/$name.log" | head -1 | cut -c1-160)"
}
# shellcheck disable=SC2046
bad wrong_type 2 "topic /fix is sensor_msgs/msg/NavSatFix; this driver reads fusion/msg/Imu or sensor_msgs/msg/Imu" \
  "$launch" $(sensors mcap "$work/bag.mcap" /fix /imu/mag /fix /fix_velocity)
# shellcheck disable=SC2046
bad no_topic 2 "has no topic /imu/nope (its topics: /imu/data (sensor_msgs/msg/Imu)" \
  "$launch" $(sensors mcap "$work/bag.mcap" /imu/nope /imu/mag /fix /fix_velocity)
size=$(stat -c %s "$work/bag.mcap")
head -c $((size * 6 / 10)) "$work/bag.mcap" >"$work/cut.mcap"
# shellcheck disable=SC2046
bad cut 0 "the file is cut short" "$launch" $(sensors mcap "$work/cut.mcap" /imu/data /imu/mag /fix /fix_velocity)
rc=0
"$fusion" mcap info "$work/cut.mcap" >"$work/info_cut.log" 2>&1 || rc=$?
[ "$rc" = 3 ] && grep -q "^problem: .*cut.mcap: byte [0-9]*: .*the file is cut short" "$work/info_cut.log" ||
  { cat "$work/info_cut.log"; fail "mcap info of a cut file: exit $rc without its problem line"; }
grep -q "^structure:   cut short (no footer)" "$work/info_cut.log" || fail "mcap info: no 'cut short'"
echo "mcap info cut.mcap: exit 3, $(grep '^problem:' "$work/info_cut.log" | cut -c1-120)"
cp "$work/bag.mcap" "$work/corrupt.mcap"
printf 'XXXXXXXX' | dd of="$work/corrupt.mcap" bs=1 seek=$((size / 3)) conv=notrunc status=none
# shellcheck disable=SC2046
bad corrupt 3 "chunk(s) could not be read and were skipped" \
  "$launch" $(sensors mcap "$work/corrupt.mcap" /imu/data /imu/mag /fix /fix_velocity)
echo "OK: record -> replay and a robot's bag replay to the CSV replay's estimates"
