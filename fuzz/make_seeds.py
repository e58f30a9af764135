#!/usr/bin/python3
"""Writes the seed corpus of every fuzz target from the real files in ../shared/data.

Usage: make_seeds.py DATA_DIR OUT_DIR
OUT_DIR/<target>/ gets small real inputs: whole small files, the first lines of large ones
(a truncated download is itself a case worth mutating), mmCIF written by python gemmi from
the PDB files, DCD and XTC subsets written by MDAnalysis, OpenDX maps in APBS's layout holding
the Coulomb potential of a PQR file's charges, and command lines for the CLI target.
"""
import glob
import os
import sys
import warnings

import gemmi
import numpy as np

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import MDAnalysis as mda
warnings.simplefilter("ignore")

MAX_SEED = 64 * 1024  # bytes: larger seeds slow every execution


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)


def text_seeds(files, out, lines=300):
    for f in files:
        data = open(f, "rb").read()
        name = os.path.basename(f)
        if len(data) <= MAX_SEED:
            write(os.path.join(out, name), data)
        head = b"".join(data.splitlines(keepends=True)[:lines])
        write(os.path.join(out, name + ".head"), head[:MAX_SEED])


def mmcif_seeds(pdbs, out):
    for f in pdbs:
        st = gemmi.read_structure(f)
        st.setup_entities()
        doc = st.make_mmcif_document()
        path = os.path.join(out, os.path.basename(f) + ".cif")
        os.makedirs(out, exist_ok=True)
        doc.write_file(path)
        data = open(path, "rb").read()
        if len(data) > MAX_SEED:
            write(path, b"".join(data.splitlines(keepends=True)[:400]))


def opendx(values, origin, delta):
    nx, ny, nz = values.shape
    out = ["# Data from surfdiff fuzz seeds (APBS layout)",
           "object 1 class gridpositions counts %d %d %d" % (nx, ny, nz),
           "origin %.6e %.6e %.6e" % tuple(origin)]
    for a in range(3):
        d = [0.0, 0.0, 0.0]
        d[a] = delta[a]
        out.append("delta %.6e %.6e %.6e" % tuple(d))
    out.append("object 2 class gridconnections counts %d %d %d" % (nx, ny, nz))
    out.append("object 3 class array type double rank 0 items %d data follows" % values.size)
    flat = values.reshape(-1)  # C order: z fastest, as APBS writes
    for i in range(0, flat.size, 3):
        out.append(" ".join("%.6e" % v for v in flat[i:i + 3]))
    out.append('attribute "dep" string "positions"')
    out.append('object "regular positions regular connections" class field')
    out.append('component "positions" value 1')
    out.append('component "connections" value 2')
    out.append('component "data" value 3')
    return ("\n".join(out) + "\n").encode()


def dx_seeds(pqr, out):
    xyz, q = [], []
    for line in open(pqr):
        if line.startswith(("ATOM", "HETATM")):
            t = line.split()
            xyz.append([float(v) for v in t[-5:-2]])
            q.append(float(t[-2]))
    xyz, q = np.array(xyz), np.array(q)
    lo, hi = xyz.min(0) - 5, xyz.max(0) + 5
    for n in (3, 6, 11):
        delta = (hi - lo) / (n - 1)
        axes = [lo[a] + delta[a] * np.arange(n) for a in range(3)]
        gx, gy, gz = np.meshgrid(*axes, indexing="ij")
        pts = np.stack([gx, gy, gz], -1).reshape(-1, 3)
        r = np.linalg.norm(pts[:, None, :] - xyz[None, :, :], axis=2).clip(min=1.0)
        phi = (332.0637 / 0.593) * (q[None, :] / (4 * r * r)).sum(1)  # kT/e, eps = 4r
        write(os.path.join(out, "coulomb_%d.dx" % n), opendx(phi.reshape(n, n, n), lo, delta))


def trajectory_seeds(topology, trajectory, out, ext, real_prefix_bytes):
    u = mda.Universe(topology, trajectory)
    for natoms, frames in ((5, 2), (40, 3)):
        sel = u.atoms[:natoms]
        path = os.path.join(out, "subset_%d.%s" % (natoms, ext))
        os.makedirs(out, exist_ok=True)
        with mda.Writer(path, n_atoms=natoms) as w:
            for ts in u.trajectory[:frames]:
                ts.dimensions = [50.0, 60.0, 70.0, 90.0, 90.0, 90.0]
                w.write(sel)
    write(os.path.join(out, "prefix." + ext), open(trajectory, "rb").read()[:real_prefix_bytes])


def cli_seeds(data, out):
    lines = [
        ["surface", data + "/zinc_fingers/1znf.pdb", "-o", "out.ply", "--spacing", "1.5", "--iso", "0.5"],
        ["surface", "x.cif", "-o", "x.ply", "--model", "2", "--chains", "A,B", "--no-hetero", "--hydrogens"],
        ["pair", "a.pqr", "b.pqr", "-o", "dir", "--potential", "dx:a.dx,b.dx", "--align-atoms", "ca"],
        ["pair", "a.pdb", "b.pdb", "-o", "dir", "--gvf-iterations", "50", "--gvf-dt", "0.15", "--map-step", "0.1",
         "--refine-levels", "2", "--max-voxels", "1000000", "--potential", "coulomb", "--no-align"],
        ["ensemble", data + "/zinc_fingers", "-o", "ens", "--pairs", "against=1znf", "--threads", "2",
         "--memory-budget", "512", "--resume", "--frames", "::7", "--topology", "t.pdb"],
        ["ensemble", "a.dcd", "-o", "e", "--frames", "10:50:5", "--pairs", "upper", "--save-pairs", "-q"],
        ["devices", "--device", "gpu"],
        ["--version"],
        ["pair", "--help"],
    ]
    for i, argv in enumerate(lines):
        write(os.path.join(out, "cmd_%d.txt" % i), ("\n".join(argv) + "\n").encode())


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    data, out = sys.argv[1], sys.argv[2]
    small_pdbs = sorted(glob.glob(data + "/zinc_fingers/*.pdb"))[:6]
    pdbs = small_pdbs + [data + "/nmr_ensembles/pdb2k39_truncated.pdb", data + "/tim/4o4v.pdb",
                         data + "/calb/1tca_md_frame2050.pdb", data + "/adk/adk_closed.pdb",
                         data + "/md_trajectories/1m40_sim.pdb", data + "/nmr_ensembles/pdb2k39_ca.pdb"]
    text_seeds(pdbs, out + "/pdb")
    mmcif_seeds(small_pdbs[:4] + [data + "/nmr_ensembles/pdb2k39_truncated.pdb", data + "/tim/4o4v.pdb"],
                out + "/mmcif")
    text_seeds(sorted(glob.glob(data + "/pqr_electrostatics/*.pqr")) + [data + "/adk/adk_open.pqr"], out + "/pqr")
    dx_seeds(data + "/pqr_electrostatics/2LZT-ASH66.pqr", out + "/dx")
    trajectory_seeds(data + "/adk/adk_closed.pdb", data + "/adk/adk_dims.dcd", out + "/dcd", "dcd", 60000)
    trajectory_seeds(data + "/md_trajectories/1m40_sim.pdb", data + "/md_trajectories/1m40_100frames.xtc",
                     out + "/xtc", "xtc", 60000)
    cli_seeds(data, out + "/cli")


if __name__ == "__main__":
    main()
