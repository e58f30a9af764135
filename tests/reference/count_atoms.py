#!/usr/bin/python3
"""Independent atom counts per model of a PDB file, with Biopython (not gemmi).

Usage: count_atoms.py FILE.pdb [--keep-waters] [--drop-hetero] [--drop-hydrogens]
Prints one line per model: the number of atoms kept. Alternate locations ' ' and 'A' are
kept, waters (HOH, WAT, DOD, H2O, TIP, TIP3, SOL) dropped unless --keep-waters.
"""
import sys
import warnings

from Bio.PDB import PDBParser

WATERS = {"HOH", "WAT", "DOD", "H2O", "TIP", "TIP3", "SOL"}


def main():
    path = sys.argv[1]
    keep_waters = "--keep-waters" in sys.argv
    drop_hetero = "--drop-hetero" in sys.argv
    drop_h = "--drop-hydrogens" in sys.argv
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        structure = PDBParser(QUIET=True).get_structure("s", path)
    for model in structure:
        n = 0
        for chain in model:
            for residue in chain.get_unpacked_list():
                water = residue.get_resname().strip() in WATERS
                if water and not keep_waters:
                    continue
                if not water and drop_hetero and residue.id[0].startswith("H_"):
                    continue
                for atom in residue.get_unpacked_list():
                    if atom.get_altloc() not in (" ", "A"):
                        continue
                    if drop_h and atom.element in ("H", "D"):
                        continue
                    n += 1
        print(n)


if __name__ == "__main__":
    main()
