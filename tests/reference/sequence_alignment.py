#!/usr/bin/python3
"""Independent global alignment scores with Biopython's PairwiseAligner and its BLOSUM62.

Usage: sequence_alignment.py score SEQ_A SEQ_B GAP_OPEN GAP_EXTEND FREE_END_GAPS(0|1)
       sequence_alignment.py matrix LETTERS
'score' prints the optimal score; a gap of length L costs GAP_OPEN + (L-1) GAP_EXTEND.
'matrix' prints BLOSUM62 rows for the given letters, space separated.
"""
import sys

from Bio import Align
from Bio.Align import substitution_matrices


def main():
    blosum = substitution_matrices.load("BLOSUM62")
    if sys.argv[1] == "matrix":
        letters = sys.argv[2]
        for a in letters:
            print(" ".join(str(int(blosum[a][b])) for b in letters))
        return
    a, b = sys.argv[2], sys.argv[3]
    gap_open, gap_extend, free = int(sys.argv[4]), int(sys.argv[5]), sys.argv[6] == "1"
    aligner = Align.PairwiseAligner()
    aligner.mode = "global"
    aligner.substitution_matrix = blosum
    aligner.open_gap_score = -gap_open
    aligner.extend_gap_score = -gap_extend
    if free:
        aligner.end_gap_score = 0
    print(int(round(aligner.score(a, b))))


if __name__ == "__main__":
    main()
