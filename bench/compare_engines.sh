#!/usr/bin/env bash
# Pairs/s of two surfdiff binaries on the same ensemble, run alternately (A B A B ...) so that
# the machine's noise falls on both alike; prints each run and the median of each, and their
# ratio B/A. Usage: bench/compare_engines.sh A_BINARY B_BINARY RUNS OUT_DIR -- ENSEMBLE ARGS...
# e.g. bench/compare_engines.sh old/surfdiff build/apps/surfdiff 3 /tmp/cmp -- ../shared/data/tim --spacing 1.0
set -euo pipefail
a=$1 b=$2 runs=$3 out=$4
shift 4
[ "${1:-}" = "--" ] && shift
mkdir -p "$out"
for i in $(seq 1 "$runs"); do
  for which in a b; do
    bin=$a; [ $which = b ] && bin=$b
    dir="$out/$which$i"
    rm -rf "$dir"
    "$bin" ensemble "$@" -o "$dir" --quiet > "$dir.log" 2>&1 || { cat "$dir.log"; exit 1; }
    /usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(sys.argv[2], s['pairs']['computed'], 'pairs', round(s['wall_s'],2), 's', round(s['pairs_per_s'],2), 'pairs/s', round(s['peak_rss_mb']), 'MB')" "$dir/summary.json" "$which$i"
  done
done | tee "$out/runs.txt"
/usr/bin/python3 - "$out/runs.txt" <<'PY'
import statistics, sys
rate = {"a": [], "b": []}
for line in open(sys.argv[1]):
    f = line.split()
    rate[f[0][0]].append(float(f[5]))
ma, mb = statistics.median(rate["a"]), statistics.median(rate["b"])
print(f"median pairs/s: A {ma:.2f}, B {mb:.2f}; B/A = {mb / ma:.3f}")
PY
