#!/usr/bin/env bash
# The default vehicle (launch_configs/demo.yaml) recorded as CSV and MCAP, then its run.mcap read
# by Foxglove's @mcap/core and compared with its CSV files (check_run.mjs): an independent reader.
#
#   record.sh FUSION_BIN      exit 0 when every check passes
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
fusion=$1
work=$(mktemp -d /tmp/fusion-mcap-record.XXXXXX)
trap 'rm -rf "$work"' EXIT

# shellcheck source=../support/test_domain.sh
source "$(dirname "${BASH_SOURCE[0]}")/../support/test_domain.sh"

timeout 200 "$fusion" launch "$here/../../launch_configs/demo.yaml" --idle 2 --duration 180 \
  --set components.recorder.parameters.output_dir="$work" \
  --set components.recorder.parameters.format=both >"$work/launch.log" 2>&1 ||
  { tail -20 "$work/launch.log"; echo "FAIL: the vehicle did not run to its end"; exit 1; }
node "$here/check_run.mjs" "$work/demo"
