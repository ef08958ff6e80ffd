#!/usr/bin/env bash
# `fusion convert` both ways on the default vehicle's run (recorded as CSV and run.mcap):
#   1. folder -> MCAP -> folder is the same folder, byte for byte (but run.mcap, not nested);
#   2. the converted MCAP is read by Foxglove's @mcap/core (read.mjs: both readers, CRCs,
#      schemas) with one channel per sensor and estimate file, as many messages as rows; and
#      the same written with lz4 and uncompressed holds the same messages;
#   3. run.mcap -> folder gives the run's own CSV files (sensors, estimates, health, truth,
#      faults, launch.yaml), byte for byte: a run.mcap alone is the whole run.
#
#   convert.sh FUSION_BIN      exit 0 when every check passes
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
fusion=$1
work=$(mktemp -d /tmp/fusion-mcap-convert.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# shellcheck source=../support/test_domain.sh
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_domain.sh"

# The run folder is reused, as a fixed run_name does: a file of an earlier run is not this run's.
mkdir -p "$work/demo"
printf 't_ns,x\n1,2\n' >"$work/demo/stale_from_an_earlier_run.csv"
timeout 200 "$fusion" launch "$here/../../launch_configs/demo.yaml" --idle 2 --duration 180 \
  --set components.recorder.parameters.output_dir="$work" \
  --set components.recorder.parameters.format=both >"$work/launch.log" 2>&1 ||
  { tail -20 "$work/launch.log"; fail "the vehicle did not run to its end"; }
run=$work/demo

"$fusion" convert "$run" "$work/converted.mcap" >"$work/to_mcap.log"
"$fusion" convert "$work/converted.mcap" "$work/back" >"$work/to_csv.log"
diff -r -x run.mcap "$run" "$work/back" || fail "folder -> MCAP -> folder changed the folder"
echo "folder -> MCAP -> folder: $(ls "$work/back" | wc -l) files, byte for byte"

node --input-type=module -e "
import { readMcap } from '$here/read.mjs';
import { readFileSync } from 'node:fs';
const m = await readMcap('$work/converted.mcap', { limit: 0 });
const rows = (f) => readFileSync('$run/' + f, 'utf8').trim().split('\n').length - 1;
for (const [topic, file] of [['/demo/imu', 'imu.csv'], ['/demo/mag', 'mag.csv'], ['/demo/gnss', 'gnss.csv'],
                             ['/demo/master/nav', 'nav_master.csv'], ['/demo/now/nav', 'nav_now.csv']]) {
  const c = m.channels.find((x) => x.topic === topic);
  if (!c) throw new Error('no channel ' + topic);
  if (c.count !== rows(file)) throw new Error(topic + ': ' + c.count + ' messages, ' + file + ' ' + rows(file) + ' rows');
}
const names = m.attachments.map((a) => a.name);
for (const f of ['truth.csv', 'faults.csv', 'launch.yaml'])
  if (!names.includes(f)) throw new Error('no attachment ' + f);
console.log('@mcap/core: ' + m.channels.length + ' channels, ' + m.indexed_count + ' messages by the index, attachments ' + names.join(' '));
"

# The writer's other compressions, read by @mcap/core (its lz4 and zstd decompressors).
for c in lz4 none; do
  "$fusion" convert "$run" "$work/converted_$c.mcap" --compression "$c" >/dev/null
done
node --input-type=module -e "
import { readMcap } from '$here/read.mjs';
const counts = {};
for (const c of ['', '_lz4', '_none']) {
  const m = await readMcap('$work/converted' + c + '.mcap', { limit: 0 });
  counts[c || 'zstd'] = [m.indexed_count, JSON.stringify(m.chunk_compressions)];
}
const n = Object.values(counts).map((x) => x[0]);
if (n.some((x) => x !== n[0])) throw new Error('the compressions hold different messages: ' + JSON.stringify(counts));
console.log('@mcap/core, every compression: ' + JSON.stringify(counts));
"
"$fusion" mcap info "$run/run.mcap" | grep -q "attachment:  stale_from_an_earlier_run.csv" &&
  fail "run.mcap holds a file of an earlier run of its folder"
"$fusion" convert "$run/run.mcap" "$work/from_run" >"$work/from_run.log"
n=0
for f in imu.csv mag.csv gnss.csv nav_*.csv health_*.csv truth.csv faults.csv launch.yaml; do
  for g in "$run"/$f; do
    cmp -s "$g" "$work/from_run/$(basename "$g")" || fail "run.mcap -> folder: $(basename "$g") differs"
    n=$((n + 1))
  done
done
echo "run.mcap -> folder: $n files equal the run's own"
grep -q "not converted: /demo/sync: the synchronizer's batches" "$work/from_run.log" ||
  fail "the synchronizer's topic was not said to be left out"
echo "OK"
