// Inputs that gemmi 0.5.7 (Debian's header-only build, used by nodes/structure.cpp) reads out of
// bounds or with undefined behaviour, refused or made safe before gemmi sees them. Each guard was
// found by a fuzzer; its input is kept in tests/regressions/ (README there) and replayed by
// test_robustness.
#pragma once

#include <optional>
#include <string>

namespace gemmi::cif {
struct Block;
}

namespace surfdiff {

// gemmi converts many mmCIF values to int (sequence numbers, ids, charges, counts) with
// gemmi::string_to_int, which accumulates the leading digits without an overflow check (signed
// overflow for e.g. an auth_seq_id of 4444444444). Throws InputError(path, "<tag>: the integer in
// '...' is out of range (beyond 32 bits)") for any value of the block (and its save frames) whose
// leading integer, read the way string_to_int reads it (spaces, a sign, digits), does not fit an
// int; an integer that long is not a sequence number, an id or a count in any real file.
void refuse_integers_beyond_int(const gemmi::cif::Block& block, const std::string& path);

// gemmi's PDB reader takes a LINK record's distance from columns 74-78 (and an SSBOND record's
// likewise) once the line is longer than 73 characters, so a line of 74-79 characters is read
// past its end (a heap overflow in fast_float). Returns the text with every LINK, SSBOND and
// CISPEP record (matched as gemmi matches them: the first four letters, any case) shorter than
// 80 columns padded with spaces to 80, the line ending kept; std::nullopt when no record needs
// it. Blank columns mean "not given" to gemmi, and surfdiff uses no connection record.
std::optional<std::string> pad_connection_records(const std::string& pdb_text);

}  // namespace surfdiff
