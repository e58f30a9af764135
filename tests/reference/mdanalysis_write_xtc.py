#!/usr/bin/python3
"""Writes an XTC through MDAnalysis's writer (xdrfile's compressor: an independent encoder, so
the reader's delta-coded "small atom" runs are exercised on real coordinates).

Usage: mdanalysis_write_xtc.py TOPOLOGY TRAJECTORY OUT.xtc FRAMES [PRECISION_DIGITS]
Copies the first FRAMES frames of TRAJECTORY (any format MDAnalysis reads) to OUT.xtc with
PRECISION_DIGITS decimal digits in nm (default 3, GROMACS's default), box 5 x 6 x 7 nm.
"""
import sys
import warnings

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import MDAnalysis as mda
warnings.simplefilter("ignore")


def main():
    if len(sys.argv) not in (5, 6):
        sys.exit(__doc__)
    topology, trajectory, out, frames = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
    digits = int(sys.argv[5]) if len(sys.argv) == 6 else 3
    universe = mda.Universe(topology, trajectory)
    with mda.Writer(out, n_atoms=universe.atoms.n_atoms, precision=digits) as writer:
        for ts in universe.trajectory[:frames]:
            ts.dimensions = [50.0, 60.0, 70.0, 90.0, 90.0, 90.0]
            writer.write(universe.atoms)
    print(frames)


if __name__ == "__main__":
    main()
