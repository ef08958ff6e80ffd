#!/usr/bin/env bash
# The whole default vehicle (launch_configs/demo.yaml: 3 sensors, synchronizer, two local
# filters, master, centralized baseline, recorder) with the IMU at 1 kHz, GNSS 10 Hz,
# magnetometer 50 Hz. A harness that prints figures, never a test (shared, noisy machines):
#
#   bench/bench_vehicle.sh [--build DIR] [--seconds S] [--domain D] [--fast-only] [--replay-only]
#                          [--before DIR] [--runs N]
#
# --fast-only runs cases 3 and 4 alone (a few minutes less); --replay-only case 4 alone;
# --before DIR (a build of an earlier commit) runs case 5 alone, N times (default 3).
#
#   1. one process at real time: the steady-state CPU share of one core of the simulated sensors,
#      the synchronizer, the filters (two locals, master, centralized, nav_now) and the
#      recorder, each measured by adding it to the process (target: the federated vehicle
#      <= 10 %);
#   2. the same vehicle split into four processes (launch_configs/demo_nodes.yaml): CPU of all
#      processes together, over case 1's whole launch file (target: <= 1.5x); and, side by side,
#      the same four processes with nav_now and the recorder in the master's process (the raw
#      IMU crossing processes), and with the synchronizer sending a message per sample;
#   3. one process, replay as fast as the pipeline takes it (speed 0, lossless flow control):
#      x real time over the whole 300 s scenario, and CPU per second of data; and the same run
#      again with the runtime's gettid cache off (FUSION_GETTID_CACHE=0, docs/runtime.md), side by
#      side: what Fast DDS's assertions cost without it;
#   4. the default vehicle as the launch files ship it (IMU 100 Hz), replay as fast as possible
#      in one process (demo.yaml) and in four (demo_nodes.yaml with its drivers at speed 0), side
#      by side: x real time over the data phase (from the IMU driver's first sample to its last,
#      its progress lines), the whole wall time with start-up and the end, CPU,
#      the peak memory of the largest process (GNU time, when installed), and whether every
#      output file of the four-process run is byte-identical to the one-process run's (the
#      health files without their CPU column).
#   5. (--before) the 1 kHz vehicle replayed as fast as possible in one process (demo.yaml) and in
#      four (demo_nodes.yaml), by this build and by the one before, alternately, N runs each: the
#      whole wall time from start to exit, x real time, CPU, and whether every output file is
#      byte-identical to the one-process run of the build before (health files without their CPU
#      column).
# CPU is user + system time of the launch and every node process it waited for (bash `times`
# of the children). S (--seconds, default 60) is the length of the long real-time runs.
# Each case also prints the estimators' own callback CPU (`fusion evaluate`, cpu_ms/s).
set -euo pipefail

calc() { awk "BEGIN{print $1}"; }  # arithmetic without bc

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$here/build
seconds=60
fast_only=0
replay_only=0
before=""
runs=3
domain=${FUSION_DOMAIN_ID:-91}
while [ $# -gt 0 ]; do
  case $1 in
    --build) build=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --fast-only) fast_only=1; shift ;;
    --replay-only) replay_only=1; fast_only=1; shift ;;
    --before) before=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    -h|--help) sed -n 2,26p "$0"; exit 0 ;;
    *) echo "bench_vehicle: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
fusion=$build/bin/fusion
[ -x "$fusion" ] || { echo "bench_vehicle: $fusion not found: build first (scripts/dev build)" >&2; exit 2; }
export FUSION_DOMAIN_ID=$domain

work=$(mktemp -d /tmp/fusion-bench-vehicle.XXXXXX)
trap 'rm -rf "$work"' EXIT
# The default scenario with the IMU at 1 kHz (the first rate_hz after `imu:`).
awk '/^imu:/{imu=1} imu && /rate_hz:/{sub(/rate_hz: *[0-9.]+/, "rate_hz: 1000"); imu=0} {print}' \
  "$here/launch_configs/scenarios/ground_drive.yaml" > "$work/ground_drive_1khz.yaml"
grep -q "rate_hz: 1000" "$work/ground_drive_1khz.yaml" || { echo "bench_vehicle: could not set the IMU rate" >&2; exit 1; }
data_s=$(awk '/duration_s/{for(i=1;i<=NF;i++) if($i ~ /duration_s/){v=$(i+1); gsub(/[^0-9.]/,"",v); s+=v}} END{print s}' \
  <(sed -n '/^segments:/,/^imu:/p' "$work/ground_drive_1khz.yaml"))

# run NAME FILE SPEED DURATION [fusion launch options...] -> prints "wall_s cpu_s" and leaves the
# run in $work/NAME
run() {
  local name=$1 file=$2 speed=$3 duration=$4
  shift 4
  local sets=(--set "components.recorder.parameters.output_dir=$work/$name"
              --set "components.recorder.parameters.run_name=run")
  for s in imu mag gnss; do
    sets+=(--set "components.$s.parameters.scenario=$work/ground_drive_1khz.yaml"
           --set "components.$s.parameters.speed=$speed")
  done
  local idle=()
  [ "$speed" = 0 ] && idle=(--idle 2)
  local t0 t1
  t0=$(date +%s.%N)
  ( "$fusion" launch "$file" --duration "$duration" "${idle[@]}" "${sets[@]}" "$@" > "$work/$name.log" 2>&1
    times > "$work/$name.times" )
  t1=$(date +%s.%N)
  # `times` line 2: children's user and system time, e.g. "0m3.097s 0m0.522s"
  local cpu
  cpu=$(sed -n 2p "$work/$name.times" | awk '{
    n=split($1,u,/[ms]/); m=split($2,s,/[ms]/); print u[1]*60+u[2] + s[1]*60+s[2]}')
  echo "$(calc "$t1 - $t0") $cpu"
}

# Steady-state CPU share at real time: the CPU of a short and of a long run, divided by the
# difference of their durations (start-up, discovery and the scenario's validation cancel out).
share() {  # NAME FILE [launch options...] -> prints the share of one core in %
  local name=$1 file=$2
  shift 2
  local w1 c1 w2 c2
  read -r w1 c1 < <(run "$name-short" "$file" 1 5 "$@")
  read -r w2 c2 < <(run "$name-long" "$file" 1 $((5 + seconds)) "$@")
  calc "100 * ($c2 - $c1) / ($w2 - $w1)"
}

estimators() {  # the per-estimator callback CPU of a run
  "$fusion" evaluate "$work/$1/run" --skip 10 2>/dev/null |
    awk '/^(centralized|local_|master)/{printf "      %-12s %6.3f ms/s of data, hor. RMSE %.3f m\n", $1, $12, $3}'
}

printf "bench_vehicle: default vehicle, IMU 1 kHz / GNSS 10 Hz / mag 50 Hz (cases 1-3), %s s scenario, %d cores, %s\n" \
  "$data_s" "$(nproc)" "$(date -u +%FT%TZ)"

# One process with a growing part of the vehicle: `--node vehicle` runs only the listed
# components, the rest are parked in a node that is not started.
demo=$here/launch_configs/demo.yaml
# The drivers would wait match_timeout_s (10 s) for the parked components' first heartbeats (and
# their readers) before streaming: a 5-s run would stream nothing, so they do not wait here.
part() {  # the components of node `vehicle`, the others in node `parked` (no spaces: word-split)
  echo --set "nodes.vehicle.components=[$1]" --set "nodes.parked.components=[$2]" --node vehicle \
    --set components.imu.parameters.match_timeout_s=0 \
    --set components.mag.parameters.match_timeout_s=0 \
    --set components.gnss.parameters.match_timeout_s=0
}
if [ -n "$before" ]; then
  [ -x "$before/bin/fusion" ] || { echo "bench_vehicle: $before/bin/fusion not found" >&2; exit 2; }
  # same FILE BUILD NAME: the 1 kHz replay of FILE by BUILD -> "wall cpu", the run in $work/NAME
  same() {
    local differ="" n=0
    for f in "$work/$1/run"/*.csv; do
      local b
      b=$(basename "$f")
      if [[ $b == health_* ]]; then
        cmp -s <(awk -F, '{NF--; print}' OFS=, "$f") <(awk -F, '{NF--; print}' OFS=, "$work/$2/run/$b") || differ+=" $b"
      else
        cmp -s "$f" "$work/$2/run/$b" || differ+=" $b"
      fi
      n=$((n + 1))
    done
    [ -z "$differ" ] && echo "identical ($n files)" || echo "DIFFERENT:$differ"
  }
  echo "5. the 1 kHz vehicle, replay as fast as possible, the whole launch; $runs runs of each, alternately"
  printf "   %-34s %8s %12s %8s  %s\n" "" "wall [s]" "x real time" "CPU [s]" "output vs the build before, one process"
  for i in $(seq 1 "$runs"); do
    for b in before now; do
      dir=$([ $b = before ] && echo "$before" || echo "$build")
      # Each build with its own launch files (the source tree it was configured from).
      src=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$dir/CMakeCache.txt")
      for layout in demo demo_nodes; do
        name=$b-$layout-$i
        read -r wall cpu < <(fusion="$dir/bin/fusion" run "$name" "$src/launch_configs/$layout.yaml" 0 600)
        verdict=$(same before-demo-1 "$name")
        printf "   %-34s %8.2f %11.0fx %8.2f  %s\n" "$b, $( [ $layout = demo ] && echo 1 || echo 4 ) process(es), run $i" \
          "$wall" "$(calc "$data_s / $wall")" "$cpu" "$verdict"
      done
    done
  done
  exit 0
fi

if [ "$fast_only" = 0 ]; then
echo "1. one process at real time (steady state, from runs of 5 s and $((5 + seconds)) s)"
# shellcheck disable=SC2046
s1=$(share sensors "$demo" $(part "imu,mag,gnss" "sync,local_gnss,local_mag,master,centralized,now,recorder"))
# shellcheck disable=SC2046
s2=$(share sync "$demo" $(part "imu,mag,gnss,sync" "local_gnss,local_mag,master,centralized,now,recorder"))
# shellcheck disable=SC2046
s3=$(share filters "$demo" $(part "imu,mag,gnss,sync,local_gnss,local_mag,master,centralized,now" "recorder"))
s4=$(share full "$demo" --node vehicle)
printf "   %-58s %6.1f %% of one core\n" "simulated sensors (3 scenario integrations, error models)" "$s1" \
  "synchronizer" "$(calc "$s2 - $s1")" \
  "two local filters + master + centralized + nav_now" "$(calc "$s3 - $s2")" \
  "recorder (every topic to CSV, truth at 100 Hz)" "$(calc "$s4 - $s3")" \
  "the whole launch file" "$s4" \
  "the federated vehicle (synchronizer, filters, master, nav_now)" "$(calc "$s3 - $s1")"
echo "   target: the federated vehicle <= 10 % of one core"

echo "2. four processes (demo_nodes.yaml), real time"
n4=$(share nodes "$here/launch_configs/demo_nodes.yaml")
printf "   all processes together: %.1f %% of one core (%.1fx one process)\n" "$n4" "$(calc "$n4 / $s4")"
# The same four processes with the consumers of the raw IMU stream (nav_now reads it, the recorder
# it and nav_now's output) in the master's process instead of the sensors': such a stream is
# written one sample at a time, and each sample that crosses processes costs wake-ups.
n4m=$(share nodes-master "$here/launch_configs/demo_nodes.yaml" \
  --set "nodes.sensors.components=[imu,mag,gnss,sync]" \
  --set "nodes.master.components=[master,centralized,now,recorder]")
printf "   the same, nav_now and the recorder in the master's process: %.1f %% (%.1fx one process)\n" \
  "$n4m" "$(calc "$n4m / $s4")"
# And the synchronizer sending a message per sample (batch_max 1) instead of per release.
n4b=$(share nodes-unbatched "$here/launch_configs/demo_nodes.yaml" \
  --set "components.sync.parameters.batch_max=1")
printf "   the same as shipped, a message per synchronized sample (batch_max 1): %.1f %% (%.1fx one process)\n" \
  "$n4b" "$(calc "$n4b / $s4")"
echo "   target: <= 1.5x one process"
fi

if [ "$replay_only" = 0 ]; then
echo "3. one process, replay as fast as possible (speed 0), whole scenario"
read -r wall cpu < <(run fast1 "$demo" 0 600)
busy=$wall  # the whole launch: start-up, and the end 0.2 s after the data is through
printf "   %.1f s of wall time (all of it) for %s s of data: %.0fx real time; CPU %.2f s = %.2f ms per s of data\n" \
  "$busy" "$data_s" "$(calc "$data_s / $busy")" "$cpu" "$(calc "1000 * $cpu / $data_s")"
estimators fast1
read -r wall0 cpu0 < <(FUSION_GETTID_CACHE=0 run fast0 "$demo" 0 600)
busy0=$wall0
printf "   gettid cache off (FUSION_GETTID_CACHE=0): %.1f s: %.0fx real time; CPU %.2f s = %.2f ms per s of data\n" \
  "$busy0" "$(calc "$data_s / $busy0")" "$cpu0" "$(calc "1000 * $cpu0 / $data_s")"
printf "   the cache makes the replay %.2fx faster and takes %.2fx less CPU\n" \
  "$(calc "$busy0 / $busy")" "$(calc "$cpu0 / $cpu")"
fi

echo "4. the default vehicle as shipped (IMU 100 Hz), replay as fast as possible: 1 and 4 processes"
gtime=$(command -v /usr/bin/time || true)
shipped() {  # NAME FILE -> prints "wall_s cpu_s peak_kB data_wall_s" and leaves the run in $work/NAME/run
  local name=$1 file=$2 t0 t1 cpu peak=""
  local sets=(--set "components.recorder.parameters.output_dir=$work/$name"
              --set "components.recorder.parameters.run_name=run" --set log_level=info
              --set "components.imu.parameters.progress_period_s=0.5")
  for s in imu mag gnss; do sets+=(--set "components.$s.parameters.speed=0"); done
  t0=$(date +%s.%N)
  if [ -n "$gtime" ]; then
    ( "$gtime" -f "%M" -o "$work/$name.peak" "$fusion" launch "$file" --duration 600 --idle 2 \
        "${sets[@]}" > "$work/$name.log" 2>&1
      times > "$work/$name.times" )
    peak=$(tail -1 "$work/$name.peak")
  else
    ( "$fusion" launch "$file" --duration 600 --idle 2 "${sets[@]}" > "$work/$name.log" 2>&1
      times > "$work/$name.times" )
  fi
  t1=$(date +%s.%N)
  cpu=$(sed -n 2p "$work/$name.times" | awk '{
    n=split($1,u,/[ms]/); m=split($2,s,/[ms]/); print u[1]*60+u[2] + s[1]*60+s[2]}')
  # The data phase: the IMU driver's first and last progress lines (data seconds, wall stamps).
  local phase
  phase=$(grep -E '\] imu: [0-9.e+-]+ s of data' "$work/$name.log" | awk '{
      split($1, t, "T"); split(t[2], h, ":"); w = h[1] * 3600 + h[2] * 60 + h[3];
      d = $5 + 0; if (n == 0) { w0 = w; d0 = d } w1 = w; d1 = d; n++ }
      END { if (n >= 2 && w1 > w0) printf "%.3f", (d1 - d0) / (w1 - w0); else print "-" }')
  echo "$(calc "$t1 - $t0") $cpu ${peak:--} $phase"
}
demo_short=$here/launch_configs/demo.yaml
data_shipped=300
read -r b1 c1 m1 x1 < <(shipped one "$demo_short")
read -r b4 c4 m4 x4 < <(shipped four "$here/launch_configs/demo_nodes.yaml")
printf "   %-16s %14s %18s %10s %16s\n" "" "wall [s]" "x real time (data)" "CPU [s]" "peak RSS [MB]"
for r in "1 process $b1 $c1 $m1 $x1" "4 processes $b4 $c4 $m4 $x4"; do
  set -- $r
  mb=$([ "$5" = - ] && echo - || printf "%.1f" "$(calc "$5 / 1024")")
  printf "   %-16s %6.1f (%4.0fx) %18s %10.2f %16s\n" "$1 $2" "$3" "$(calc "$data_shipped / $3")" \
    "$([ "$6" = - ] && echo - || printf "%.0fx" "$6")" "$4" "$mb"
done
printf "   CPU of 4 processes over 1: %.2f; wall time includes start-up and the end (a node ends 0.2 s\n   after its data is through; across processes the end travels from node to node)\n" \
  "$(calc "$c4 / $c1")"
same=0; differ=""
for f in "$work/one/run"/*.csv; do
  b=$(basename "$f")
  if [[ $b == health_* ]]; then  # the last column is the filter's own CPU time
    cmp -s <(awk -F, '{NF--; print}' OFS=, "$f") <(awk -F, '{NF--; print}' OFS=, "$work/four/run/$b") || differ+=" $b"
  else
    cmp -s "$f" "$work/four/run/$b" || differ+=" $b"
  fi
  same=$((same + 1))
done
if [ -z "$differ" ]; then
  echo "   the four-process run's $same output files are byte-identical to the one-process run's"
else
  echo "   DIFFERENT from the one-process run:$differ"
fi
