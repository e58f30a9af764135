#!/usr/bin/env bash
# The paper-scale matrix on this machine: every ordered pair of the 101-frame XTC in
# shared/data/md_trajectories (10 201 pairs, the diagonal included; the 101 self pairs run no
# stage) at 1.0 A, in one surfdiff process. Samples the journal (pairs done) and the process's
# RSS every 2 s into OUT/samples.tsv, then plots pairs/s and RSS over time into OUT/xtc_run.png
# and prints wall, peak RSS and the RSS spread once the member cache has filled.
# Usage: bench/xtc_run.sh OUT [SURFDIFF] [EXTRA ENSEMBLE ARGS...]
set -euo pipefail
out=${1:?usage: bench/xtc_run.sh OUT [SURFDIFF] [ARGS...]}
here=$(cd "$(dirname "$0")/.." && pwd)
sd=${2:-$here/build/apps/surfdiff}
shift $(($# >= 2 ? 2 : 1))
data=${SURFDIFF_DATA:-$here/../shared/data}/md_trajectories
rm -rf "$out" && mkdir -p "$out"
"$sd" ensemble "$data/1m40_100frames.xtc" --topology "$data/1m40_sim.pdb" --spacing 1.0 -o "$out/run" "$@" \
  >"$out/run.log" 2>&1 &
pid=$!
t0=$(date +%s%N)
printf 't_s\tpairs\trss_mb\n' >"$out/samples.tsv"
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS/ {print $2 / 1024}' /proc/$pid/status 2>/dev/null || true)
  pairs=0
  [[ -f $out/run/journal.jsonl ]] && pairs=$(($(wc -l <"$out/run/journal.jsonl") - 1))
  ms=$((($(date +%s%N) - t0) / 1000000))
  [[ -n $rss ]] && printf '%d.%03d\t%d\t%.0f\n' $((ms / 1000)) $((ms % 1000)) "$((pairs < 0 ? 0 : pairs))" "$rss" >>"$out/samples.tsv"
  sleep 2
done
wait "$pid" || { cat "$out/run.log"; exit 1; }
tail -3 "$out/run.log"
/usr/bin/python3 - "$out" <<'PY'
import csv, json, statistics, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
out = sys.argv[1]
rows = [(float(r["t_s"]), int(r["pairs"]), float(r["rss_mb"])) for r in csv.DictReader(open(out + "/samples.tsv"), delimiter="\t")]
s = json.load(open(out + "/run/summary.json"))
t = [r[0] for r in rows]; pairs = [r[1] for r in rows]; rss = [r[2] for r in rows]
# pairs/s over a 20 s window
rate_t, rate = [], []
for i in range(len(rows)):
    j = max(0, i - 10)
    if t[i] > t[j]:
        rate_t.append(t[i]); rate.append((pairs[i] - pairs[j]) / (t[i] - t[j]))
# RSS once the member cache has filled: from the first pair by which as many distinct members
# have been used as the cache holds (summary.json's member_cache; a member is in the cache by
# the time its first pair completes). Under the block issue order the last members of the first
# source block enter late (about 190 s into a 310 s run here), so a fixed fraction of the run
# would count the cache's own filling as growth.
seen, filled_at = set(), None
with open(out + "/run/journal.jsonl") as journal:
    next(journal)  # the header
    for n, line in enumerate(journal, 1):
        p = json.loads(line)
        seen.update((p["source"], p["target"]))
        if len(seen) >= min(s["member_cache"], len(s["paths"])):
            filled_at = n
            break
filled = [r for r in rows if filled_at is not None and r[1] >= filled_at] or rows[-1:]
flat = [r[2] for r in filled]
med = statistics.median(flat)
spread = (min(flat) / med - 1, max(flat) / med - 1)
fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
ax[0].plot(rate_t, rate)
ax[0].set_ylabel("pairs/s (20 s window)")
ax[0].set_title(f"101-frame XTC, all {s['pairs']['computed']} ordered pairs at 1.0 Å: {s['wall_s']:.0f} s, "
                f"{s['pairs_per_s']:.1f} pairs/s")
ax[1].plot(t, rss)
ax[1].axhline(med, color="grey", lw=0.5)
ax[1].axvline(filled[0][0], color="grey", lw=0.5, ls="--")
ax[1].set_ylabel("RSS (MB)")
ax[1].set_xlabel("time (s)")
fig.tight_layout()
fig.savefig(out + "/xtc_run.png", dpi=100)
print(f"wall {s['wall_s']:.1f} s, {s['pairs_per_s']:.2f} pairs/s, peak RSS {s['peak_rss_mb']:.0f} MB; "
      f"RSS once the member cache has filled (t >= {filled[0][0]:.0f} s, pair {filled_at}): median {med:.0f} MB, "
      f"{100*spread[0]:+.1f} % / {100*spread[1]:+.1f} %")
print(f"plot: {out}/xtc_run.png")
PY
