#!/usr/bin/python3
"""Writes an mmCIF copy of a PDB file with python gemmi (an independent writer for the reader tests).

Usage: write_mmcif.py IN.pdb OUT.cif
"""
import sys

import gemmi

st = gemmi.read_structure(sys.argv[1])
st.setup_entities()
st.make_mmcif_document().write_file(sys.argv[2])
