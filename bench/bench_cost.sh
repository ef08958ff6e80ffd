#!/usr/bin/env bash
# What the default vehicle costs as it grows, for sizing a vehicle's computers. A harness that
# prints figures, never a test (shared, noisy machines):
#
#   bench/bench_cost.sh [--build DIR] [--rates "100 400 1000 2000"] [--locals "2 4 8"]
#                       [--locals-rate HZ] [--runs N] [--domain D]
#
#   1. CPU per second of data against the IMU rate: launch_configs/demo.yaml (one process) with
#      the scenario's imu.rate_hz set to each of --rates (magnetometer 50 Hz and GNSS 10 Hz as
#      shipped), replayed as fast as the pipeline takes it (speed 0, lossless);
#   2. the same against the number of local filters: demo.yaml with 2, 4 or 8 locals at
#      --locals-rate (default 100 Hz), half of them GNSS-aided and half magnetometer-aided with
#      the non-holonomic constraint (demo.yaml's local_gnss and local_mag, and copies of them),
#      each with beta 1/N, all fused by the master (N must be even).
#
# Each row: the whole launch's CPU (user + system of the launch and its children, bash `times`)
# per second of data, per IMU sample, and the wall time; the smallest of N runs (default 2).
# Below each table: the straight line through the rows by least squares (fixed cost + cost per
# IMU sample, or + cost per local) and the largest row's distance from it, so linear growth is a
# number; and each estimator's own callback CPU (`fusion evaluate`, ms per s of data) in the
# largest case.
set -euo pipefail

calc() { awk "BEGIN{print $1}"; }  # arithmetic without bc

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$here/build
rates="100 400 1000 2000"
locals="2 4 8"
locals_rate=100
runs=2
domain=${FUSION_DOMAIN_ID:-92}
while [ $# -gt 0 ]; do
  case $1 in
    --build) build=$2; shift 2 ;;
    --rates) rates=$2; shift 2 ;;
    --locals) locals=$2; shift 2 ;;
    --locals-rate) locals_rate=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    -h|--help) sed -n 2,22p "$0"; exit 0 ;;
    *) echo "bench_cost: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
fusion=$build/bin/fusion
[ -x "$fusion" ] || { echo "bench_cost: $fusion not found: build first (scripts/dev build)" >&2; exit 2; }
export FUSION_DOMAIN_ID=$domain
demo=$here/launch_configs/demo.yaml

work=$(mktemp -d /tmp/fusion-bench-cost.XXXXXX)
trap 'rm -rf "$work"' EXIT

scenario() {  # RATE -> the default scenario with the IMU at RATE (the first rate_hz after `imu:`)
  local f=$work/ground_drive_$1.yaml
  awk -v r="$1" '/^imu:/{imu=1} imu && /rate_hz:/{sub(/rate_hz: *[0-9.]+/, "rate_hz: " r); imu=0} {print}' \
    "$here/launch_configs/scenarios/ground_drive.yaml" > "$f"
  grep -q "rate_hz: $1\$" "$f" || { echo "bench_cost: could not set the IMU rate to $1" >&2; exit 1; }
  echo "$f"
}
data_s=$(awk '/duration_s/{for(i=1;i<=NF;i++) if($i ~ /duration_s/){v=$(i+1); gsub(/[^0-9.]/,"",v); s+=v}} END{print s}' \
  <(sed -n '/^segments:/,/^imu:/p' "$here/launch_configs/scenarios/ground_drive.yaml"))

# run NAME SCENARIO [fusion launch options...] -> "wall_s cpu_s", the run in $work/NAME/run.
# A run that fails, or whose IMU did not stream the whole scenario, stops the harness.
run() {
  local name=$1 scen=$2
  shift 2
  local sets=(--set "components.recorder.parameters.output_dir=$work/$name"
              --set "components.recorder.parameters.run_name=run" --set log_level=warn)
  for s in imu mag gnss; do
    sets+=(--set "components.$s.parameters.scenario=$scen" --set "components.$s.parameters.speed=0")
  done
  local t0 t1 rc=0
  t0=$(date +%s.%N)
  ( "$fusion" launch "$demo" --duration 1200 --idle 2 "${sets[@]}" "$@" > "$work/$name.log" 2>&1
    echo $? > "$work/$name.rc"; times > "$work/$name.times" )
  t1=$(date +%s.%N)
  rc=$(cat "$work/$name.rc")
  if [ "$rc" != 0 ]; then
    echo "bench_cost: the run $name ended with exit code $rc:" >&2
    tail -5 "$work/$name.log" >&2
    exit 1
  fi
  local cpu
  cpu=$(sed -n 2p "$work/$name.times" | awk '{
    n=split($1,u,/[ms]/); m=split($2,s,/[ms]/); print u[1]*60+u[2] + s[1]*60+s[2]}')
  echo "$(calc "$t1 - $t0") $cpu"
}

best() {  # NAME SCENARIO [options...] -> "wall cpu" of the run with the least CPU of $runs
  local name=$1 scen=$2 bw="" bc=""
  shift 2
  for i in $(seq 1 "$runs"); do
    read -r w c < <(run "$name-$i" "$scen" "$@")
    if [ -z "$bc" ] || awk "BEGIN{exit !($c < $bc)}"; then bw=$w; bc=$c; cp -r "$work/$name-$i" "$work/$name"; fi
  done
  echo "$bw $bc"
}

estimators() {  # RUN: each estimator's callback CPU
  "$fusion" evaluate "$work/$1/run" --skip 10 2>/dev/null |
    awk '/^(centralized|local_|master)/ && $12 + 0 == $12 {printf "      %-14s %7.3f ms per s of data\n", $1, $12}'
}

# fit "x y" lines on stdin -> "a b worst": y = a + b x by least squares, the largest |residual| / y
fit() {
  awk '{x[NR]=$1; y[NR]=$2; sx+=$1; sy+=$2; sxx+=$1*$1; sxy+=$1*$2}
       END{n=NR; b=(n*sxy-sx*sy)/(n*sxx-sx*sx); a=(sy-b*sx)/n; w=0
           for(i=1;i<=n;i++){r=y[i]-(a+b*x[i]); if(r<0)r=-r; if(r/y[i]>w)w=r/y[i]}
           printf "%.6f %.6f %.3f\n", a, b, w}'
}

# row X RATE FIT NAME SCENARIO [options...]: runs NAME, prints its row (X, CPU per s of data, per
# IMU sample at RATE, wall, x real time) and adds "X CPU" to the file FIT
row() {
  local x=$1 rate=$2 fitfile=$3 name=$4 scen=$5 w c ms
  shift 5
  read -r w c < <(best "$name" "$scen" "$@")
  ms=$(calc "1000 * $c / $data_s")
  printf "   %8s %16.1f %15.1f us %10.2f %11.0fx\n" "$x" "$ms" "$(calc "1e6 * $c / ($data_s * $rate)")" \
    "$w" "$(calc "$data_s / $w")"
  echo "$x $ms" >> "$fitfile"
}

printf "bench_cost: the default vehicle (demo.yaml, one process, %s s of data, replay as fast as possible), %d cores, %s; best of %d runs\n" \
  "$data_s" "$(nproc)" "$(date -u +%FT%TZ)" "$runs"

echo "1. against the IMU rate (2 locals, master, centralized, nav_now, recorder)"
printf "   %8s %16s %18s %10s %12s\n" "IMU [Hz]" "CPU [ms/s data]" "CPU per IMU sample" "wall [s]" "x real time"
: > "$work/fit_rate"
last=""
for r in $rates; do
  row "$r" "$r" "$work/fit_rate" "rate-$r" "$(scenario "$r")"
  last=rate-$r
done
read -r a b worst < <(fit < "$work/fit_rate")
printf "   line: %.1f ms per s of data + %.2f us per IMU sample; largest distance of a row from it %.1f %%\n" \
  "$a" "$(calc "1000 * $b")" "$(calc "100 * $worst")"
echo "   each estimator's callbacks at the highest rate:"
estimators "$last"

echo "2. against the number of local filters (IMU $locals_rate Hz; master, centralized, nav_now, recorder)"
printf "   %8s %16s %18s %10s %12s\n" "locals" "CPU [ms/s data]" "CPU per IMU sample" "wall [s]" "x real time"
scen=$(scenario "$locals_rate")
gnss_params='aiding: gnss, lever_arm_m: [0.5, 0.0, -1.2], declination_deg: 2.8, alignment_s: 50'
mag_params='aiding: "mag,nhc", declination_deg: 2.8, alignment_s: 50'
: > "$work/fit_locals"
for n in $locals; do
  [ $((n % 2)) = 0 ] || { echo "bench_cost: --locals takes even numbers (GNSS and magnetometer locals in pairs)" >&2; exit 2; }
  beta=$(calc "1.0 / $n")
  # demo.yaml's local_gnss and local_mag, then copies of them: local_gnss_2, local_mag_2, ...
  names=() sets=()
  for i in $(seq 1 "$n"); do
    k=$(((i + 1) / 2))
    if [ $((i % 2)) = 1 ]; then name=local_gnss; p=$gnss_params; else name=local_mag; p=$mag_params; fi
    if [ "$k" = 1 ]; then
      sets+=(--set "components.$name.parameters.beta=$beta")
    else
      name=${name}_$k
      sets+=(--set "components.$name={type: ins_filter, parameters: {$p, beta: $beta}}")
    fi
    names+=("$name")
  done
  list=$(IFS=,; echo "${names[*]}")
  betas=$(for i in $(seq 1 "$n"); do printf "%s%s" "$([ "$i" = 1 ] || echo ,)" "$beta"; done)
  sets+=(--set "components.master.parameters.locals=$list"
         --set "components.master.parameters.betas=[$betas]"
         --set "nodes.vehicle.components=[imu,mag,gnss,sync,$list,master,centralized,now,recorder]")
  row "$n" "$locals_rate" "$work/fit_locals" "locals-$n" "$scen" "${sets[@]}"
  last=locals-$n
done
read -r a b worst < <(fit < "$work/fit_locals")
printf "   line: %.1f ms per s of data + %.1f ms per s of data per local; largest distance of a row from it %.1f %%\n" \
  "$a" "$b" "$(calc "100 * $worst")"
echo "   each estimator's callbacks with the most locals:"
estimators "$last"
