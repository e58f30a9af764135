// Inputs that gemmi 0.5.7 (Debian's header-only build, used by nodes/structure.cpp) reads out of
// bounds, with undefined behaviour or without bound on time and memory, refused or made safe
// before gemmi sees them. Each guard was found by a fuzzer or by review of the gemmi code a fuzzer
// reached; its input is kept in tests/regressions/ (README there) and replayed by test_robustness.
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

// gemmi's make_structure builds the biological assemblies from the _pdbx_struct_assembly,
// _pdbx_struct_assembly_gen and _pdbx_struct_assembly_prop tables, and expands every operator
// range of an oper_expression eagerly (gemmi::parse_operation_expr): "1-2147483647" is two billion
// strings (minutes and tens of gigabytes, then a signed overflow at INT_MAX), a bound beyond 32
// bits a signed overflow in gemmi::no_sign_atoi; it also matches every assembly against every
// generator and property row. surfdiff uses no assemblies, so every pair and loop of the block
// whose tags begin with _pdbx_struct_assembly (any case, as gemmi matches tags) is erased before
// make_structure, which then builds none. A loop that mixes such tags with others (not valid
// mmCIF, and gemmi would still read it) gets InputError(path, "line N: a loop mixes
// _pdbx_struct_assembly tags with '<tag>'").
void drop_assembly_tables(gemmi::cif::Block& block, const std::string& path);

// gemmi's PDB reader reads some fields at fixed columns whether or not the line reaches them:
// a LINK record's distance from columns 74-78 (and an SSBOND record's likewise) once the line is
// longer than 73 characters, so a line of 74-79 characters is read past the end of its string (a
// heap overflow in fast_float); a DBREF2 record's sequence numbers from columns 46-55 and 58-67
// however short the line, so a short one is read from what an earlier, longer line left in
// gemmi's line buffer. And gemmi's lines are not always the file's: it reads 120 columns of a
// line and skips the rest only up to a byte of 0x80 or more (it compares a signed char with 0),
// reading what follows that byte as a line of its own, unseen by any check made on the file's
// lines (fuzz_pdb: an SSBOND record 73 columns long behind column 120 of an ATOM line).
// Returns the text with every line longer than 120 columns cut to 120 (the columns gemmi reads)
// and every LINK, SSBOND, CISPEP and DBREF record (matched as gemmi matches them: the first four
// letters, any case) shorter than 80 columns padded with spaces to 80, line endings kept, so that
// gemmi's lines are the text's lines; std::nullopt when no line needs either. Blank columns mean
// "not given" to gemmi, and surfdiff uses neither connection nor database-reference records.
std::optional<std::string> fit_pdb_lines_for_gemmi(const std::string& pdb_text);

// A DBREF2 record's sequence numbers are 10 columns wide (46-55, 58-67), and gemmi converts them
// with string_to_int, which has no overflow check (signed overflow for 9999999999). Throws
// InputError(path, "line N: DBREF2 record: the sequence number '...' in columns 58-67 is out of
// range (beyond 32 bits)") for such a field, read the way gemmi reads it (spaces, a sign, digits
// within the field). Meant for the text fit_pdb_lines_for_gemmi returns, where every field is the
// line's own columns.
void refuse_pdb_integers_beyond_int(const std::string& pdb_text, const std::string& path);

}  // namespace surfdiff
