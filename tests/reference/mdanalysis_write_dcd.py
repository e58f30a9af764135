#!/usr/bin/python3
"""Writes a CHARMM DCD with a unit cell through MDAnalysis's own DCD writer (an independent
writer for the reader's unit-cell path).

Usage: mdanalysis_write_dcd.py TOPOLOGY TRAJECTORY OUT.dcd FRAMES
Copies the first FRAMES frames of TRAJECTORY, each with the box 50 x 60 x 70 A, 90/90/90 deg
plus 1 A per frame on the first edge, to OUT.dcd.
"""
import sys
import warnings

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import MDAnalysis as mda
warnings.simplefilter("ignore")


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    topology, trajectory, out, frames = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
    universe = mda.Universe(topology, trajectory)
    with mda.Writer(out, n_atoms=universe.atoms.n_atoms) as writer:
        for ts in universe.trajectory[:frames]:
            ts.dimensions = [50.0 + ts.frame, 60.0, 70.0, 90.0, 90.0, 90.0]
            writer.write(universe.atoms)
    print(frames)


if __name__ == "__main__":
    main()
