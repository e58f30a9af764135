#!/usr/bin/env bash
# Builds examples/stream_frames against the installed package alone and runs it on four zinc
# fingers on two OpenCL devices (PoCL's pthread driver twice): its G and RMSD per frame must
# equal `surfdiff ensemble --pairs against=0` on the same members to 1e-6 relative, and both
# devices must have computed pairs.
set -euo pipefail
build=$1 data=$2 source=$3 surfdiff=$4
work="$build/tests/scratch/stream_frames"
source "$source/tests/build_example.sh"
build_example "$build" "$source" stream_frames "$work"
members=()
for m in 1ard 1znf 5znf 2drp1; do members+=("$data/zinc_fingers/$m.pdb"); done
export POCL_DEVICES="pthread pthread"
"$work/build/stream_frames" --device all --spacing 1.5 "${members[@]}" | tee "$work/log.txt"
"$surfdiff" ensemble "${members[@]}" --pairs against=0 --spacing 1.5 --device 0 -q -o "$work/cli" >/dev/null
python3 - "$work/log.txt" "$work/cli" <<'PY'
import csv, math, re, sys
log, cli = open(sys.argv[1]).read(), sys.argv[2]
def matrix(name):
    return [[float(c or "nan") for c in row[1:]] for row in list(csv.reader(open(f"{cli}/{name}.csv")))[1:]]
G, RMSD = matrix("G"), matrix("RMSD")
frames = re.findall(r"^frame (\d+) \S+ -> \S+  G (\S+)  D_phi \S+  RMSD (\S+)  device (\d+)$", log, re.M)
assert sorted(int(f[0]) for f in frames) == [1, 2, 3], frames
for f, g, rmsd, _ in frames:
    for name, ours, theirs in (("G", float(g), G[int(f)][0]), ("RMSD", float(rmsd), RMSD[int(f)][0])):
        assert math.isclose(ours, theirs, rel_tol=1e-6), (f, name, ours, theirs)
summary = re.search(r"^3 pairs against 1ard on 2 devices: device 0 .* (\d+) pairs; device 1 .* (\d+) pairs; 0 failed$",
                    log, re.M)
assert summary, "no summary line"
counts = [int(summary.group(1)), int(summary.group(2))]
assert sum(counts) == 3 and min(counts) > 0, counts
assert counts == [sum(f[3] == str(d) for f in frames) for d in (0, 1)], counts
print(f"stream_frames example: 3 frames agree with surfdiff ensemble (G, RMSD); pairs per device {counts}")
PY
