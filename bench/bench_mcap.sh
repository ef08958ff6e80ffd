#!/usr/bin/env bash
# What MCAP costs against CSV, side by side in one run of this script. A harness that prints
# figures, never a test (shared, noisy machines):
#
#   bench/bench_mcap.sh [--build DIR] [--domain D] [--repeat N]
#
#   1. recording: the default vehicle (launch_configs/demo.yaml) with the IMU at 1 kHz, in one
#      process as fast as it goes (speed 0), its recorder writing every topic as csv, mcap
#      (uncompressed), mcap with lz4, mcap with zstd, and mcap with zstd without the ROS 2 view
#      (mcap_ros2_view: false, noview); against the same run recording one 1 Hz
#      topic only: the recorder's CPU per second of data (the difference), and the size of what
#      it wrote (CSV files; run.mcap);
#   2. replay: the recorded 1 kHz run through tests/launch/replay_run.yaml (the drivers at speed
#      0) from its CSV files, from its run.mcap (the project's types) and from the bag
#      tests/mcap_interop/write_bag.mjs makes of it (ROS 2 types, zstd), x real time over the
#      whole launch, and whether the estimates are the CSV replay's.
# Each run is repeated N times (default 3); the minimum CPU and wall time are printed.
set -euo pipefail
calc() { awk "BEGIN{print $1}"; }
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$here/build
domain=${FUSION_DOMAIN_ID:-91}
repeat=3
while [ $# -gt 0 ]; do
  case $1 in
    --build) build=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    -h|--help) sed -n 2,18p "$0"; exit 0 ;;
    *) echo "bench_mcap: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
fusion=$build/bin/fusion
[ -x "$fusion" ] || { echo "bench_mcap: $fusion not found: build first" >&2; exit 2; }
export FUSION_DOMAIN_ID=$domain
work=$(mktemp -d /tmp/fusion-bench-mcap.XXXXXX)
trap 'rm -rf "$work"' EXIT
awk '/^imu:/{imu=1} imu && /rate_hz:/{sub(/rate_hz: *[0-9.]+/, "rate_hz: 1000"); imu=0} {print}' \
  "$here/launch_configs/scenarios/ground_drive.yaml" >"$work/ground_drive_1khz.yaml"
grep -q "rate_hz: 1000" "$work/ground_drive_1khz.yaml" || { echo "bench_mcap: no IMU rate" >&2; exit 1; }
data_s=300

# measure NAME ARGS... -> "wall_s cpu_s" (the minimum of `repeat` runs), the last run in $work/NAME
measure() {
  local name=$1 best_w="" best_c=""
  shift
  for _ in $(seq "$repeat"); do
    rm -rf "$work/$name"
    local t0 t1 cpu
    t0=$(date +%s.%N)
    ( "$fusion" launch "$@" --idle 2 --duration 600 \
        --set components.recorder.parameters.output_dir="$work" \
        --set components.recorder.parameters.run_name="$name" >"$work/$name.log" 2>&1
      times >"$work/$name.times" ) || { tail -5 "$work/$name.log"; echo "bench_mcap: $name failed" >&2; exit 1; }
    t1=$(date +%s.%N)
    cpu=$(sed -n 2p "$work/$name.times" | awk '{n=split($1,u,/[ms]/); m=split($2,s,/[ms]/); print u[1]*60+u[2]+s[1]*60+s[2]}')
    local w
    w=$(calc "$t1 - $t0")
    if [ -z "$best_c" ] || awk "BEGIN{exit !($cpu < $best_c)}"; then best_c=$cpu; fi
    if [ -z "$best_w" ] || awk "BEGIN{exit !($w < $best_w)}"; then best_w=$w; fi
  done
  echo "$best_w $best_c"
}
sim=()
for s in imu mag gnss; do sim+=(--set "components.$s.parameters.scenario=$work/ground_drive_1khz.yaml"); done

echo "== recording: the 1 kHz vehicle, one process, speed 0, $data_s s of data, min of $repeat runs"
read -r _ base_c < <(measure base "$here/launch_configs/demo.yaml" "${sim[@]}" \
  --set components.recorder.parameters.record=master/nav)
printf '%-14s %10s %16s %12s\n' "format" "CPU s" "recorder ms/s" "written MB"
printf '%-14s %10.2f %16s %12s\n' "(1 Hz only)" "$base_c" "-" "-"
for f in csv mcap:none mcap:lz4 mcap:zstd mcap:zstd:noview; do
  fmt=${f%%:*}
  sets=(--set "components.recorder.parameters.format=$fmt")
  if [ "$fmt" = mcap ]; then
    c=${f#mcap:}
    sets+=(--set "components.recorder.parameters.mcap_compression=${c%%:*}")
    [[ $f == *:noview ]] && sets+=(--set components.recorder.parameters.mcap_ros2_view=false)
  fi
  name=rec_${f//:/_}
  read -r _ c < <(measure "$name" "$here/launch_configs/demo.yaml" "${sim[@]}" "${sets[@]}")
  if [ "$fmt" = csv ]; then
    bytes=$(find "$work/$name" -name '*.csv' ! -name truth.csv -printf '%s\n' | awk '{s+=$1} END{print s}')
  else
    bytes=$(stat -c %s "$work/$name/run.mcap")
  fi
  printf '%-14s %10.2f %16.2f %12.1f\n' "$f" "$c" "$(calc "1000 * ($c - $base_c) / $data_s")" \
    "$(calc "$bytes / 1e6")"
done
echo "(CSV: every file but truth.csv, which the simulation writes in both; run.mcap holds it as an"
echo " attachment, and every sensor and estimate twice: in its own type and as the ROS 2 view)"

echo "== replay of the recorded 1 kHz run (tests/launch/replay_run.yaml, speed 0), min of $repeat runs"
"$fusion" launch "$here/launch_configs/demo.yaml" "${sim[@]}" --idle 2 --duration 600 \
  --set components.recorder.parameters.output_dir="$work" --set components.recorder.parameters.run_name=rec \
  --set components.recorder.parameters.format=both >"$work/rec.log" 2>&1
node "$here/tests/mcap_interop/write_bag.mjs" "$work/rec" "$work/bag.mcap" >/dev/null
src() {  # SOURCE FILE [IMU MAG GNSS VELOCITY]
  local a=() s
  for s in imu mag gnss; do
    a+=(--set "components.$s.parameters.source=$1" --set "components.$s.parameters.file=$2")
  done
  if [ $# -gt 2 ]; then
    a+=(--set "components.imu.parameters.topic=$3" --set "components.mag.parameters.topic=$4"
        --set "components.gnss.parameters.topic=$5")
    [ -n "${6:-}" ] && a+=(--set "components.gnss.parameters.velocity_topic=$6")
  fi
  printf '%s\n' "${a[@]}"
}
printf '%-34s %8s %8s %12s %s\n' "source" "wall s" "CPU s" "x real time" "estimates"
for case in "csv|replay|$work/rec" "run.mcap (own types)|mcap|$work/rec/run.mcap|/demo/imu|/demo/mag|/demo/gnss" \
            "bag (ROS 2 types, zstd)|mcap|$work/bag.mcap|/imu/data|/imu/mag|/fix|/fix_velocity"; do
  IFS='|' read -r label s f t1 t2 t3 t4 <<<"$case"
  mapfile -t args < <(src "$s" "$f" ${t1:+"$t1"} ${t2:+"$t2"} ${t3:+"$t3"} ${t4:+"$t4"})
  name=replay_${s}_${label%% *}
  name=${name//[^a-zA-Z0-9_]/_}
  read -r w c < <(measure "$name" "$here/tests/launch/replay_run.yaml" "${args[@]}")
  [ "$s" = replay ] && ref=$name
  verdict="reference"
  if [ "$name" != "${ref:-}" ]; then
    differ=""
    for g in "$work/$ref"/nav_*.csv; do
      cmp -s "$g" "$work/$name/$(basename "$g")" || differ="$differ $(basename "$g" .csv)"
    done
    verdict=${differ:+differ:$differ}
    verdict=${verdict:-identical}
  fi
  printf '%-34s %8.2f %8.2f %12.1f %s\n' "$label" "$w" "$c" "$(calc "$data_s / $w")" "$verdict"
done
