#!/usr/bin/python3
"""Independent superposition with Biopython's Superimposer on given atom pairs.

Usage: superpose.py SOURCE.pdb TARGET.pdb PAIRS.txt
PAIRS.txt: one pair a line, "schain sseq sicode sname tchain tseq ticode tname", '_' for a
blank chain id or insertion code. Atoms with alternate locations use altloc 'A'.
Prints the RMSD (Å), then the rotation R (row-major, x -> R x + t) and t of source onto target.
"""
import sys
import warnings

from Bio.PDB import PDBParser, Superimposer


def find(model, chain, seq, icode, name):
    chain = " " if chain == "_" else chain
    icode = " " if icode == "_" else icode
    for residue in model[chain].get_unpacked_list():
        if residue.id[1] == int(seq) and residue.id[2] == icode and name in residue:
            atom = residue[name]
            if atom.is_disordered():
                atom = atom.disordered_get("A") if atom.disordered_has_id("A") else atom.selected_child
            return atom
    raise SystemExit(f"atom not found: {chain} {seq} {icode} {name}")


def main():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        source = PDBParser(QUIET=True).get_structure("s", sys.argv[1])[0]
        target = PDBParser(QUIET=True).get_structure("t", sys.argv[2])[0]
    moving, fixed = [], []
    with open(sys.argv[3]) as f:
        for line in f:
            p = line.split()
            if len(p) != 8:
                continue
            moving.append(find(source, *p[0:4]))
            fixed.append(find(target, *p[4:8]))
    sup = Superimposer()
    sup.set_atoms(fixed, moving)
    rot, tran = sup.rotran  # Biopython: moved = coord @ rot + tran
    print(f"{sup.rms:.6f}")
    print(" ".join(f"{rot[j][i]:.8f}" for i in range(3) for j in range(3)))
    print(" ".join(f"{x:.6f}" for x in tran))


if __name__ == "__main__":
    main()
