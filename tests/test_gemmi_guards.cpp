// The guards against inputs gemmi 0.5.7 mishandles (nodes/gemmi_guards.hpp), each found by a fuzzer
// or by reading the gemmi code one reached, and a check that they take away nothing surfdiff reads;
// their inputs are replayed by Robustness.FuzzRegressionsStayFixed (test_robustness.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <gemmi/cif.hpp>     // cif::read_memory
#include <gemmi/cifdoc.hpp>
#include <gemmi/mmcif.hpp>   // make_structure: what gemmi builds from the whole document
#include <gemmi/pdb.hpp>     // read_pdb_from_memory: what gemmi builds from the whole file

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
// out of memory in gemmi::impl::parse_operation_expr), and reads one residue past a chain's end
// for a SIFTS row of its last residue (mmcif/sifts-row-for-last-residue-gemmi-overread: ASan
// heap-buffer-overflow in read_sifts_unp). surfdiff reads only the atoms: every table but
// _atom_site is dropped before make_structure, and the atoms read as without the others.
TEST(Robustness, MmcifTablesOtherThanAtomSiteAreDroppedBeforeGemmi) {
  const std::string dir = test::scratch_dir("rob_cif_atom_site");
  const std::string header = "data_x\n_entity.id 1\n_entity.type polymer\n";
  const std::string atoms =
      "loop_\n_atom_site.group_PDB\n_atom_site.id\n_atom_site.type_symbol\n"
      "_atom_site.label_atom_id\n_atom_site.label_alt_id\n_atom_site.label_comp_id\n"
      "_atom_site.label_asym_id\n_atom_site.label_entity_id\n_atom_site.label_seq_id\n"
      "_atom_site.pdbx_PDB_ins_code\n_atom_site.Cartn_x\n_atom_site.Cartn_y\n_atom_site.Cartn_z\n"
      "_atom_site.occupancy\n_atom_site.B_iso_or_equiv\n_atom_site.auth_seq_id\n"
      "_atom_site.auth_asym_id\n_atom_site.pdbx_PDB_model_num\n"
      "ATOM 1 N N . LYS A 1 1 ? 1.0 2.0 3.0 1 10.0 1 A 1\n"
      "ATOM 2 C CA . LYS A 1 1 ? 2.4 2.0 3.0 1 10.0 1 A 1\n"
      "ATOM 3 C CA . GLY A 1 2 ? 5.8 2.0 3.0 1 10.0 2 A 1\n";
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
  // A SIFTS row for the first of the two residues (gemmi stops at the second, inside the chain).
  const std::string sifts =
      "loop_\n_pdbx_sifts_xref_db.entity_id\n_pdbx_sifts_xref_db.asym_id\n_pdbx_sifts_xref_db.seq_id_ordinal\n"
      "_pdbx_sifts_xref_db.seq_id\n_pdbx_sifts_xref_db.observed\n_pdbx_sifts_xref_db.unp_res\n"
      "_pdbx_sifts_xref_db.unp_num\n_pdbx_sifts_xref_db.unp_acc\n1 A 1 1 y K 101 P00000\n";
  // These tables are what gemmi reads the assemblies and the SIFTS numbers from: unguarded,
  // "(1-3)" is one assembly of three operators and the first residue has UniProt number 101;
  // guarded, there is neither, no other table is left, and the atom table is whole.
  const std::string small = header + atoms + assembly("'(1-3)'") + sifts;
  gemmi::cif::Document doc = gemmi::cif::read_memory(small.data(), small.size(), "small.cif");
  const gemmi::Structure unguarded = gemmi::make_structure(doc);
  ASSERT_EQ(unguarded.assemblies.size(), 1u);
  ASSERT_EQ(unguarded.assemblies[0].generators.size(), 1u);
  EXPECT_EQ(unguarded.assemblies[0].generators[0].operators.size(), 3u);
  EXPECT_EQ(unguarded.models.at(0).chains.at(0).residues.at(0).sifts_unp.num, 101);
  gemmi::cif::Block& block = doc.blocks.at(0);
  keep_only_atom_site(block, "small.cif");
  const gemmi::Structure guarded = gemmi::make_structure(doc);
  EXPECT_TRUE(guarded.assemblies.empty());
  EXPECT_TRUE(guarded.entities.empty());
  EXPECT_EQ(guarded.models.at(0).chains.at(0).residues.at(0).sifts_unp.num, 0);
  EXPECT_EQ(guarded.models.at(0).chains.at(0).residues.size(), 2u);
  EXPECT_EQ(block.find("_atom_site.", {"id"}).length(), 3);
  for (const gemmi::cif::Item& item : block.items)  // only the atom loop is left
    EXPECT_TRUE(item.type == gemmi::cif::ItemType::Erased || item.type == gemmi::cif::ItemType::Loop);

  const std::string path = dir + "/x.cif";
  test::write_file(path, header + atoms);
  const std::vector<Structure> plain = read_structures(path);
  ASSERT_EQ(plain.size(), 1u);
  ASSERT_EQ(plain[0].atoms.size(), 3u);
  // A range to INT_MAX (an unguarded gemmi needs tens of gigabytes), one whose bound overflows
  // gemmi::no_sign_atoi, and a SIFTS row for the last residue (read past the chain's end
  // unguarded): read at once, the same atoms.
  const std::string last_residue_sifts = sifts.substr(0, sifts.size() - 22) + "1 A 1 2 y G 102 P00000\n";
  for (const std::string& tables : {assembly("1-2147483647"), assembly("'(1-99999999999)'"), last_residue_sifts}) {
    SCOPED_TRACE(tables);
    test::write_file(path, header + atoms + tables);
    const std::vector<Structure> s = read_structures(path);
    ASSERT_EQ(s.size(), 1u);
    ASSERT_EQ(s[0].atoms.size(), plain[0].atoms.size());
    for (std::size_t i = 0; i < s[0].atoms.size(); ++i) EXPECT_EQ(s[0].atoms[i].position, plain[0].atoms[i].position);
  }
  const fs::path regressions = fs::path(SURFDIFF_SOURCE_DIR) / "tests" / "regressions" / "mmcif";
  test::write_file(path, test::read_file((regressions / "assembly-operator-range-to-int-max-gemmi-expansion").string()));
  EXPECT_EQ(read_structures(path).at(0).atoms.size(), 1u);
  test::write_file(path, test::read_file((regressions / "sifts-row-for-last-residue-gemmi-overread").string()));
  EXPECT_EQ(read_structures(path).at(0).atoms.size(), 16u);
  // A loop that mixes an atom tag with another category's (not valid mmCIF) is refused.
  test::write_file(path, header + atoms + "loop_\n_atom_site.footnote_id\n_struct_keywords.text\n1 x\n");
  expect_input_error([&] { read_structures(path); }, path, "line 26: a loop mixes _atom_site tags with '_struct_keywords.text'");
}

// fuzz_pdb found gemmi reading past a line's end in the records around the atoms: a LINK record's
// distance from columns 74-78 of a 73-column line (regression pdb/short-link-record-gemmi-overflow),
// an SSBOND record behind column 120, where gemmi skips only up to a byte of 0x80 or more and reads
// the rest as a record of its own (pdb/ssbond-record-behind-column-120-gemmi-overflow), and DBREF2
// sequence numbers beyond 32 bits, also from a short line's stale buffer
// (pdb/dbref2-sequence-number-beyond-int-gemmi-overflow, pdb/short-dbref2-record-stale-gemmi-buffer).
// gemmi is given only the atom and model records, cut to 80 columns; every other line is emptied.
TEST(Robustness, PdbRecordsOtherThanAtomsAreEmptiedForGemmi) {
  const std::string atom80 = "ATOM      1  N   CYS A   3      10.000  10.000  10.000  1.00  0.00           N  ";
  ASSERT_EQ(atom80.size(), 80u);
  const std::string link73 = "LINK         ZN    ZN A 101                 SG  CYS A   3     1555   1555";
  ASSERT_EQ(link73.size(), 73u);
  const std::string behind = "\xe9" + link73;  // a Latin-1 letter, then a record for gemmi
  const std::string text = atom80 + "   1ABC" + behind + "\r\n" +             // 0: cut to 80, CR kept
                           "hetatm    2 ZN    ZN A 101      11.000  10.000  10.000  1.00  0.00\n" +  // 1: any case
                           link73 + "\r\n" +                                     // 2: emptied, CR kept
                           "MODEL        1\n" + "TER\n" + "ter    3      CYS A   3\n" +  // 3-5
                           "TER1\n" + "ENDMDL\n" + "ENDX\n" + "END\n" +          // 6-9: TER1, ENDX are not records
                           "REMARK   1" + std::string(110, ' ') + behind + "\n" +  // 10: emptied, behind and all
                           "DBREF2 1ABC A     P12345" + std::string(21, ' ') + "         1  9999999999\n" +  // 11
                           "LIN";                                                 // 12: no newline added
  const std::string atoms = pdb_atom_records_for_gemmi(text);
  const std::vector<std::string> in = lines_of(text), out = lines_of(atoms);
  ASSERT_EQ(in.size(), 13u);
  ASSERT_EQ(out.size(), 12u);  // the last line, emptied, had no newline: nothing is left of it
  const std::vector<std::string> expected = {atom80 + "\r", in[1], "\r", in[3], in[4], in[5], "",
                                             in[7], "", in[9], "", ""};
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(out[i], expected[i]) << "line " << i;
  EXPECT_EQ(atoms.back(), '\n');
  EXPECT_EQ(pdb_atom_records_for_gemmi(""), "");

  // A real file with those records inserted before its atoms reads atom for atom as the plain
  // file: a 73-column LINK, a REMARK carrying a LINK behind column 120 (an overflow in gemmi, seen
  // by the sanitized build, were they given to it), and DBREF2 numbers beyond 32 bits, one in a
  // short record after a REMARK with digits in those columns.
  const std::string dir = test::scratch_dir("rob_pdb_atoms_only");
  const std::string original = test::read_file(test::data("zinc_fingers/1znf.pdb"));
  std::vector<std::string> lines = lines_of(original);
  const auto first_atom = std::find_if(lines.begin(), lines.end(), [](const std::string& l) { return is_atom_line(l); });
  lines.insert(first_atom, {link73.substr(0, 74 - 1 - 3) + "2.0", in[10], in[11],
                            "REMARK 999" + std::string(47, ' ') + "9999999999", "DBREF2 1ABC A"});
  test::write_file(dir + "/records.pdb", join_lines(lines));
  const Structure with_records = read_structures(dir + "/records.pdb").at(0);
  const Structure plain = read_structures(test::data("zinc_fingers/1znf.pdb")).at(0);
  ASSERT_EQ(with_records.atoms.size(), plain.atoms.size());
  for (std::size_t i = 0; i < plain.atoms.size(); ++i) {
    EXPECT_EQ(with_records.atoms[i].name, plain.atoms[i].name);
    EXPECT_EQ(with_records.atoms[i].position, plain.atoms[i].position);
  }
}

// What the guards take away is nothing surfdiff reads: on real files, gemmi given the guarded text
// builds the same models, chains, residues and atoms as gemmi given the whole file (1tca written
// as mmCIF by python gemmi, with connections, secondary structure, assemblies and cell; and the
// shared PDB files with their SSBOND, LINK, HELIX, SHEET, REMARK and CONECT records).
TEST(Robustness, GemmiReadsTheSameAtomsFromTheGuardedText) {
  const auto expect_same_atoms = [](const gemmi::Structure& whole, const gemmi::Structure& guarded) {
    ASSERT_EQ(whole.models.size(), guarded.models.size());
    std::size_t atoms = 0;
    for (std::size_t m = 0; m < whole.models.size(); ++m) {
      const gemmi::Model &wm = whole.models[m], &gm = guarded.models[m];
      EXPECT_EQ(wm.name, gm.name);
      ASSERT_EQ(wm.chains.size(), gm.chains.size());
      for (std::size_t c = 0; c < wm.chains.size(); ++c) {
        const gemmi::Chain &wc = wm.chains[c], &gc = gm.chains[c];
        EXPECT_EQ(wc.name, gc.name);
        ASSERT_EQ(wc.residues.size(), gc.residues.size()) << wc.name;
        for (std::size_t r = 0; r < wc.residues.size(); ++r) {
          const gemmi::Residue &wr = wc.residues[r], &gr = gc.residues[r];
          EXPECT_EQ(wr.name, gr.name);
          EXPECT_EQ(wr.seqid, gr.seqid);
          EXPECT_EQ(wr.het_flag, gr.het_flag);
          ASSERT_EQ(wr.atoms.size(), gr.atoms.size()) << wr.name << wr.seqid.str();
          for (std::size_t i = 0; i < wr.atoms.size(); ++i, ++atoms) {
            const gemmi::Atom &wa = wr.atoms[i], &ga = gr.atoms[i];
            EXPECT_EQ(wa.name, ga.name);
            EXPECT_EQ(wa.altloc, ga.altloc);
            EXPECT_EQ(wa.element, ga.element);
            EXPECT_EQ(wa.pos.x, ga.pos.x);
            EXPECT_EQ(wa.pos.y, ga.pos.y);
            EXPECT_EQ(wa.pos.z, ga.pos.z);
          }
        }
      }
    }
    EXPECT_GT(atoms, 100u);
  };

  const std::string dir = test::scratch_dir("rob_guarded_same_atoms");
  const std::string cif = dir + "/1tca.cif";
  const test::CommandResult r =
      test::run({test::python3(), std::string(SURFDIFF_SOURCE_DIR) + "/tests/reference/write_mmcif.py",
                 test::data("calb/1tca.pdb"), cif});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string text = test::read_file(cif);
  gemmi::cif::Document doc = gemmi::cif::read_memory(text.data(), text.size(), cif.c_str());
  const gemmi::Structure whole_cif = gemmi::make_structure(doc);
  ASSERT_FALSE(whole_cif.assemblies.empty());  // the file has the tables the guard drops
  ASSERT_FALSE(whole_cif.connections.empty());
  keep_only_atom_site(doc.blocks.at(0), cif);
  const gemmi::Structure guarded_cif = gemmi::make_structure(doc);
  EXPECT_TRUE(guarded_cif.assemblies.empty());
  EXPECT_TRUE(guarded_cif.connections.empty());
  expect_same_atoms(whole_cif, guarded_cif);

  for (const char* name : {"calb/1tca.pdb", "tim/1if2.pdb", "tim/4o4v.pdb", "adk/adk_open.pdb",
                           "nmr_ensembles/1l2y.pdb", "zinc_fingers/1znf.pdb"}) {
    SCOPED_TRACE(name);
    const std::string pdb = test::read_file(test::data(name));
    const std::string atoms = pdb_atom_records_for_gemmi(pdb);
    EXPECT_EQ(std::count(atoms.begin(), atoms.end(), '\n'), std::count(pdb.begin(), pdb.end(), '\n'));
    const gemmi::Structure whole = gemmi::read_pdb_from_memory(pdb.data(), pdb.size(), name);
    const gemmi::Structure guarded = gemmi::read_pdb_from_memory(atoms.data(), atoms.size(), name);
    EXPECT_TRUE(guarded.connections.empty());
    expect_same_atoms(whole, guarded);
  }
}
