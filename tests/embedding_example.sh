#!/usr/bin/env bash
# Installs surfdiff from the build tree into a scratch prefix, builds the embedding example
# against the installed CMake package alone, and runs it on three zinc fingers.
set -euo pipefail
build=$1 data=$2 source=$3
work="$build/tests/scratch/embedding"
source "$source/tests/build_example.sh"
build_example "$build" "$source" embed_custom_attribute "$work"
out="$work/out"
"$work/build/hydrophobicity_matrix" "$out" "$data/zinc_fingers/1ard.pdb" "$data/zinc_fingers/1znf.pdb" \
    "$data/zinc_fingers/5znf.pdb" | tee "$work/log.txt"
grep -q "9 pairs (9 seen by our node)" "$work/log.txt"
# The custom attribute's matrix: every off-diagonal cell present and positive.
python3 - "$out/D_phi.csv" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
assert rows[0][1:] == ["1ard", "1znf", "5znf"], rows[0]
for i, row in enumerate(rows[1:]):
    for j, cell in enumerate(row[1:]):
        v = float(cell)
        assert (v < 1e-4) if i == j else (v > 0.01), (i, j, v)
print("embedding example: custom-attribute matrix OK")
PY
# The Python module, where the build made it: importable from the installed prefix alone.
if [ -d "$work/prefix/lib/python3/dist-packages/surfdiff" ]; then
  (cd "$work" && PYTHONPATH="$work/prefix/lib/python3/dist-packages" /usr/bin/python3 -c "
import surfdiff, sys
assert surfdiff.__file__.startswith(sys.argv[1]), surfdiff.__file__
r = surfdiff.surface(sys.argv[2], spacing=1.5)
assert r['#V'] > 1000 and r['triangles'].shape[1] == 3
print('installed Python module: surface of 1znf with', r['#V'], 'vertices')" "$work/prefix" "$data/zinc_fingers/1znf.pdb")
fi
