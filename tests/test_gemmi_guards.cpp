// The guards against inputs gemmi 0.5.7 mishandles (nodes/gemmi_guards.hpp), each found by a fuzzer
// or by reading the gemmi code one reached; their inputs are replayed by
// Robustness.FuzzRegressionsStayFixed (test_robustness.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <gemmi/cif.hpp>     // cif::read_memory
#include <gemmi/cifdoc.hpp>
#include <gemmi/mmcif.hpp>   // make_structure: what gemmi builds from the assembly tables

#include "nodes/error.hpp"
#include "nodes/gemmi_guards.hpp"
#include "nodes/structure.hpp"
#include "test_support.hpp"

using namespace surfdiff;
using test::expect_input_error;
using test::is_atom_line;
using test::join_lines;
using test::lines_of;
namespace fs = std::filesystem;

// gemmi reads mmCIF sequence numbers, ids and charges into int without an overflow check
// (found by fuzz_mmcif): a value beyond 32 bits is refused by name first; the largest int is read.
TEST(Robustness, MmcifIntegersBeyond32BitsAreRefusedByTag) {
  const std::string dir = test::scratch_dir("rob_cif_int");
  const auto cif = [](const std::string& serial, const std::string& auth_seq_id) {
    return "data_x\nloop_\n_atom_site.group_PDB\n_atom_site.id\n_atom_site.type_symbol\n"
           "_atom_site.label_atom_id\n_atom_site.label_alt_id\n_atom_site.label_comp_id\n"
           "_atom_site.label_asym_id\n_atom_site.label_entity_id\n_atom_site.label_seq_id\n"
           "_atom_site.pdbx_PDB_ins_code\n_atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\n"
           "_atom_site.occupancy\n_atom_site.B_iso_or_equiv\n_atom_site.auth_seq_id\n"
           "_atom_site.auth_asym_id\n_atom_site.pdbx_PDB_model_num\n"
           "ATOM " + serial + " N N . LYS A 1 1 ? 1.0 2.0 3.0 1 10.0 " + auth_seq_id + " A 1\n";
  };
  const std::string path = dir + "/x.cif";
  test::write_file(path, cif("1", "4444444444"));
  expect_input_error([&] { read_structures(path); }, path, "_atom_site.auth_seq_id: the integer in '4444444444' is out of range");
  test::write_file(path, cif("1", "2147483648"));
  expect_input_error([&] { read_structures(path); }, path, "_atom_site.auth_seq_id");
  test::write_file(path, cif("-2147483649", "1"));
  expect_input_error([&] { read_structures(path); }, path, "_atom_site.id");
  for (const char* edge : {"2147483647", "-2147483648"}) {
    test::write_file(path, cif("1", edge));
    const std::vector<Structure> s = read_structures(path);
    ASSERT_EQ(s.size(), 1u) << edge;
    EXPECT_EQ(s[0].atoms.size(), 1u) << edge;
  }
}

// Found by reading the gemmi code fuzz_mmcif reaches (not by the fuzzer): gemmi's make_structure
// expands every operator range of _pdbx_struct_assembly_gen.oper_expression into strings, two
// billion for "1-2147483647" (regression mmcif/assembly-operator-range-to-int-max-gemmi-expansion:
// out of memory in gemmi::impl::parse_operation_expr). surfdiff reads no assemblies: their tables
// are dropped before make_structure, and the atoms read as without them.
TEST(Robustness, MmcifAssemblyTablesAreDroppedBeforeGemmi) {
  const std::string dir = test::scratch_dir("rob_cif_assembly");
  const std::string atoms =
      "data_x\nloop_\n_atom_site.group_PDB\n_atom_site.id\n_atom_site.type_symbol\n"
      "_atom_site.label_atom_id\n_atom_site.label_alt_id\n_atom_site.label_comp_id\n"
      "_atom_site.label_asym_id\n_atom_site.label_entity_id\n_atom_site.label_seq_id\n"
      "_atom_site.pdbx_PDB_ins_code\n_atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\n"
      "_atom_site.occupancy\n_atom_site.B_iso_or_equiv\n_atom_site.auth_seq_id\n"
      "_atom_site.auth_asym_id\n_atom_site.pdbx_PDB_model_num\n"
      "ATOM 1 N N . LYS A 1 1 ? 1.0 2.0 3.0 1 10.0 1 A 1\n"
      "ATOM 2 C CA . LYS A 1 1 ? 2.4 2.0 3.0 1 10.0 1 A 1\n";
  const auto oper_list_matrix = [] {  // the twelve tags gemmi needs to read an operator
    std::string tags;
    for (int i = 1; i <= 3; ++i)
      for (int j = 1; j <= 3; ++j) tags += "_pdbx_struct_oper_list.matrix[" + std::to_string(i) + "][" + std::to_string(j) + "]\n";
    for (int i = 1; i <= 3; ++i) tags += "_pdbx_struct_oper_list.vector[" + std::to_string(i) + "]\n";
    return tags;
  };
  const auto assembly = [&](const std::string& oper_expression) {
    return "_pdbx_struct_assembly.id 1\n_pdbx_struct_assembly.details author_defined_assembly\n"
           "_pdbx_struct_assembly.method_details ?\n_pdbx_struct_assembly.oligomeric_details monomeric\n"
           "_PDBX_STRUCT_ASSEMBLY.oligomeric_count 1\n"  // tags match in any case, in gemmi too
           "loop_\n_pdbx_struct_assembly_gen.assembly_id\n_pdbx_struct_assembly_gen.oper_expression\n"
           "_pdbx_struct_assembly_gen.asym_id_list\n1 " + oper_expression + " A\n"
           "loop_\n_pdbx_struct_oper_list.id\n_pdbx_struct_oper_list.type\n" + oper_list_matrix() +
           "1 'identity operation' 1 0 0 0 1 0 0 0 1 0 0 0\n2 'identity operation' 1 0 0 0 1 0 0 0 1 0 0 0\n"
           "3 'identity operation' 1 0 0 0 1 0 0 0 1 0 0 0\n";
  };
  // The tables are what gemmi builds assemblies from: unguarded, "(1-3)" is one assembly of three
  // operators; dropped, there is none, and the operator list (not an assembly table) stays.
  const std::string small = atoms + assembly("'(1-3)'");
  gemmi::cif::Document doc = gemmi::cif::read_memory(small.data(), small.size(), "small.cif");
  const gemmi::Structure unguarded = gemmi::make_structure(doc);
  ASSERT_EQ(unguarded.assemblies.size(), 1u);
  ASSERT_EQ(unguarded.assemblies[0].generators.size(), 1u);
  EXPECT_EQ(unguarded.assemblies[0].generators[0].operators.size(), 3u);
  drop_assembly_tables(doc.blocks.at(0), "small.cif");
  EXPECT_TRUE(gemmi::make_structure(doc).assemblies.empty());
  EXPECT_EQ(doc.blocks.at(0).find("_pdbx_struct_oper_list.", {"id"}).length(), 3);

  const std::string path = dir + "/x.cif";
  test::write_file(path, atoms);
  const std::vector<Structure> plain = read_structures(path);
  ASSERT_EQ(plain.size(), 1u);
  ASSERT_EQ(plain[0].atoms.size(), 2u);
  // A range to INT_MAX (an unguarded gemmi needs tens of gigabytes), one whose bound overflows
  // gemmi::no_sign_atoi, and the regression input itself: read at once, the same atoms.
  for (const char* oper : {"1-2147483647", "'(1-99999999999)'", "'(1-60)'"}) {
    SCOPED_TRACE(oper);
    test::write_file(path, atoms + assembly(oper));
    const std::vector<Structure> s = read_structures(path);
    ASSERT_EQ(s.size(), 1u);
    ASSERT_EQ(s[0].atoms.size(), plain[0].atoms.size());
    for (std::size_t i = 0; i < s[0].atoms.size(); ++i) EXPECT_EQ(s[0].atoms[i].position, plain[0].atoms[i].position);
  }
  const fs::path regression = fs::path(SURFDIFF_SOURCE_DIR) / "tests" / "regressions" / "mmcif" /
                              "assembly-operator-range-to-int-max-gemmi-expansion";
  test::write_file(path, test::read_file(regression.string()));
  EXPECT_EQ(read_structures(path).at(0).atoms.size(), 1u);
  // A loop that mixes an assembly tag with another category's (not valid mmCIF) is refused.
  test::write_file(path, atoms + "loop_\n_pdbx_struct_assembly_gen.assembly_id\n_struct_keywords.text\n1 x\n");
  expect_input_error([&] { read_structures(path); }, path,
                     "line 23: a loop mixes _pdbx_struct_assembly tags with '_struct_keywords.text'");
}

// fuzz_pdb: gemmi reads a LINK record's distance from columns 74-78 once the line (with its
// newline) is longer than 73 characters, past the end of a shorter line (regression
// pdb/short-link-record-gemmi-overflow). Connection and DBREF records are padded to 80 columns
// first, and lines cut to the 120 columns gemmi reads: behind column 120 gemmi skips only up to
// a byte of 0x80 or more and reads the rest as a record of its own (regression
// pdb/ssbond-record-behind-column-120-gemmi-overflow).
TEST(Robustness, PdbLinesAreFittedForGemmi) {
  const std::string pad5(5, ' ');
  const std::string link73 = "LINK         ZN    ZN A 101                 SG  CYS A   3     1555   1555";
  ASSERT_EQ(link73.size(), 73u);
  const std::string text = "ATOM      1  N   CYS A   3      10.000  10.000  10.000  1.00  0.00           N\n" +
                           link73 + "\r\n" + "ssbond   1 CYS A    3    CYS A   26\n" +
                           "CISPEP   1 GLY A  10    PRO A  11          0       -1.23\n" +
                           "LINKR" + std::string(75, 'x') + "\n" + "SSBON\n" + "dbref2 1ABC A\n" + "LIN";
  const std::optional<std::string> padded = fit_pdb_lines_for_gemmi(text);
  ASSERT_TRUE(padded.has_value());
  const std::vector<std::string> in = lines_of(text), out = lines_of(*padded);
  ASSERT_EQ(out.size(), in.size());
  EXPECT_EQ(out[0], in[0]);                                        // ATOM: untouched
  EXPECT_EQ(out[1], link73 + std::string(7, ' ') + "\r");          // CR kept after the padding
  EXPECT_EQ(out[2].size(), 80u);                                   // lower case matches too
  EXPECT_EQ(out[2].substr(0, in[2].size()), in[2]);
  EXPECT_EQ(out[3].size(), 80u);                                   // CISPEP
  EXPECT_EQ(out[4], in[4]);                                        // already 80 columns
  EXPECT_EQ(out[5], "SSBON" + std::string(75, ' '));
  EXPECT_EQ(out[6], "dbref2 1ABC A" + std::string(67, ' '));       // DBREF, DBREF1, DBREF2
  EXPECT_EQ(out[7], "LIN");                                        // not a record name
  EXPECT_EQ(padded->back(), 'N');                                  // no newline added at the end
  EXPECT_FALSE(fit_pdb_lines_for_gemmi("ATOM\nHETATM\nLINK" + std::string(76, ' ') + "\n" + std::string(120, 'x'))
                   .has_value());  // 120 columns: all of it is read
  // Longer lines are cut to 120 columns, their line ending kept; what follows a Latin-1 letter
  // behind column 120 does not become a record.
  const std::string remark120 = "REMARK   1 AUTH   M.J.MULLER" + std::string(92, ' ');
  const std::string behind = "\xe9LINK         ZN    ZN A 101                 SG  CYS A   3     1555   1555";
  const std::optional<std::string> cut =
      fit_pdb_lines_for_gemmi(remark120 + behind + "\r\n" + std::string(121, 'y') + "\n" + remark120 + "\n");
  ASSERT_TRUE(cut.has_value());
  EXPECT_EQ(*cut, remark120 + "\r\n" + std::string(120, 'y') + "\n" + remark120 + "\n");

  // A real file with a short LINK record, and one behind column 120 of a REMARK (an overflow in
  // gemmi, seen by the sanitized build, were the lines not cut), reads as it does without them.
  const std::string dir = test::scratch_dir("rob_short_link");
  const std::string original = test::read_file(test::data("zinc_fingers/1znf.pdb"));
  std::vector<std::string> lines = lines_of(original);
  const auto first_atom = std::find_if(lines.begin(), lines.end(), [](const std::string& l) { return is_atom_line(l); });
  const auto at = lines.insert(first_atom, link73.substr(0, 74 - 1 - 3) + "2.0");  // 73 characters, distance cut
  lines.insert(at, remark120 + behind);
  test::write_file(dir + "/link.pdb", join_lines(lines));
  test::write_file(dir + "/plain.pdb", original);
  const Structure with_link = read_structures(dir + "/link.pdb").at(0);
  const Structure plain = read_structures(dir + "/plain.pdb").at(0);
  ASSERT_EQ(with_link.atoms.size(), plain.atoms.size());
  for (std::size_t i = 0; i < plain.atoms.size(); ++i) {
    EXPECT_EQ(with_link.atoms[i].name, plain.atoms[i].name);
    EXPECT_EQ(with_link.atoms[i].position.x, plain.atoms[i].position.x);
  }
}

// fuzz_pdb: gemmi converts a DBREF2 record's 10-column sequence numbers with string_to_int, which
// overflows an int for 9999999999 (regression pdb/dbref2-sequence-number-beyond-int-gemmi-overflow),
// and reads them from a short line's stale buffer (pdb/short-dbref2-record-stale-gemmi-buffer).
TEST(Robustness, PdbDbref2NumbersBeyond32BitsAreRefused) {
  const std::string dir = test::scratch_dir("rob_dbref2");
  const std::string atom = "ATOM      1  N   CYS A   3      10.000  10.000  10.000  1.00  0.00           N\n";
  const std::string dbref1 = "DBREF1 1ABC A    1   100  UNP                  EXAMPLE_HUMAN\n";
  // DBREF2: seqBegin in columns 46-55, seqEnd in 58-67.
  const auto dbref2 = [](const std::string& begin, const std::string& end) {
    return "DBREF2 1ABC A     P12345" + std::string(21, ' ') + begin + "  " + end + "\n";
  };
  const std::string path = dir + "/x.pdb";
  test::write_file(path, dbref1 + dbref2("         1", "9999999999") + atom);
  expect_input_error([&] { read_structures(path); }, path,
                     "line 2: DBREF2 record: the sequence number '9999999999' in columns 58-67 is out of range");
  test::write_file(path, dbref1 + dbref2("2147483648", "       100") + atom);
  expect_input_error([&] { read_structures(path); }, path, "'2147483648' in columns 46-55");
  // INT_MAX fits; a digit in column 56 is past the field and not read (as by gemmi).
  for (const std::string& gap : {std::string("  "), std::string("9 ")}) {
    test::write_file(path, dbref1 + "DBREF2 1ABC A     P12345" + std::string(21, ' ') + "2147483647" + gap + "2147483647\n" + atom);
    const std::vector<Structure> s = read_structures(path);
    ASSERT_EQ(s.size(), 1u) << gap;
    EXPECT_EQ(s[0].atoms.size(), 1u) << gap;
  }
  // A short DBREF2 after a line with digits in those columns: padded, so not read from the stale
  // line buffer, and the file reads.
  test::write_file(path, dbref1 + "REMARK 999" + std::string(47, ' ') + "9999999999\n" + "DBREF2 1ABC A\n" + atom);
  EXPECT_EQ(read_structures(path).at(0).atoms.size(), 1u);
  // Only DBREF2 holds numbers there: a DBREF1 whose 20-column id code (48-67) is digits reads.
  test::write_file(path, "DBREF1 1ABC A    1   100  UNP" + std::string(18, ' ') + "99999999999999999999\n" + atom);
  EXPECT_EQ(read_structures(path).at(0).atoms.size(), 1u);
}
