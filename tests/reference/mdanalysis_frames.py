#!/usr/bin/python3
"""Independent trajectory coordinates from MDAnalysis (its own DCD and XTC readers).

Usage: mdanalysis_frames.py TOPOLOGY TRAJECTORY OUT.bin [FRAME ...]
Writes OUT.bin, little-endian: int32 total frames, int32 atoms, int32 frames written, then per
written frame: int32 frame number (0-based) and atoms x 3 float32 positions in Angstrom
(MDAnalysis converts XTC nm to Angstrom). Without FRAME arguments every frame is written.
Prints "frames atoms" on stdout.
"""
import sys
import warnings

import numpy as np

# MDAnalysis's deprecation notices would clutter the test log; it resets the filters on import.
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import MDAnalysis as mda
warnings.simplefilter("ignore")


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    topology, trajectory, out = sys.argv[1:4]
    universe = mda.Universe(topology, trajectory)
    traj = universe.trajectory
    frames = [int(f) for f in sys.argv[4:]] or list(range(len(traj)))
    with open(out, "wb") as f:
        np.array([len(traj), universe.atoms.n_atoms, len(frames)], dtype="<i4").tofile(f)
        for frame in frames:
            ts = traj[frame]
            np.array([ts.frame], dtype="<i4").tofile(f)
            np.ascontiguousarray(ts.positions, dtype="<f4").tofile(f)
    print(len(traj), universe.atoms.n_atoms)


if __name__ == "__main__":
    main()
