// Rigid alignment and residue matching: RMSDs against Biopython on the same atoms, known transforms, sequence alignment against Biopython.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "nodes/alignment.hpp"
#include "nodes/error.hpp"
#include "nodes/residue_matching.hpp"
#include "nodes/structure.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

std::string reference_script(const std::string& name) {
  return std::string(SURFDIFF_SOURCE_DIR) + "/tests/reference/" + name;
}

Structure first_model(const std::string& rel) { return read_structures(test::data(rel))[0]; }

struct Reference {
  double rmsd = -1;
  double r[9] = {};
  double t[3] = {};
};

// Biopython's Superimposer (tests/reference/superpose.py) on exactly the matched atom pairs.
Reference biopython_superposition(const Structure& s, const Structure& t, const Alignment& al, const std::string& tag) {
  auto field = [](const std::string& v) { return v.empty() || v == " " ? std::string("_") : v; };
  std::ostringstream pairs;
  for (const auto& [i, j] : al.atom_pairs) {
    const Atom &a = s.atoms[i], &b = t.atoms[j];
    pairs << field(a.chain) << ' ' << a.seqid << ' ' << field(std::string(1, a.icode)) << ' ' << a.name << ' '
          << field(b.chain) << ' ' << b.seqid << ' ' << field(std::string(1, b.icode)) << ' ' << b.name << '\n';
  }
  const std::string file = test::scratch_dir("alignment_" + tag) + "/pairs.txt";
  test::write_file(file, pairs.str());
  const test::CommandResult r = test::run({test::python3(), reference_script("superpose.py"), s.path, t.path, file});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  Reference ref;
  std::istringstream in(r.out);
  in >> ref.rmsd;
  for (double& x : ref.r) in >> x;
  for (double& x : ref.t) in >> x;
  EXPECT_TRUE(bool(in)) << r.out;
  return ref;
}

// Our alignment and Biopython's agree on RMSD (1e-3 Å), rotation (1e-4) and translation (1e-3 Å).
void expect_matches_biopython(const Structure& s, const Structure& t, const Alignment& al, const std::string& tag) {
  const Reference ref = biopython_superposition(s, t, al, tag);
  EXPECT_NEAR(al.rmsd, ref.rmsd, 1e-3) << tag;
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(al.source_to_target.r[k / 3][k % 3], ref.r[k], 1e-4) << tag;
  EXPECT_NEAR(al.source_to_target.t.x, ref.t[0], 1e-3) << tag;
  EXPECT_NEAR(al.source_to_target.t.y, ref.t[1], 1e-3) << tag;
  EXPECT_NEAR(al.source_to_target.t.z, ref.t[2], 1e-3) << tag;
  std::cout << "[ RMSD     ] " << tag << ": " << al.rmsd << " A over " << al.matched_atoms << " atoms, "
            << al.matched_residues << " residues (Biopython " << ref.rmsd << ")\n";
}

double det(const RigidTransform& x) {
  const auto& r = x.r;
  return r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
         r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
}

RigidTransform axis_angle(Vec3 axis, float angle, Vec3 t) {
  axis = normalized(axis);
  const float c = std::cos(angle), s = std::sin(angle), C = 1 - c;
  RigidTransform x;
  const float ux = axis.x, uy = axis.y, uz = axis.z;
  const float r[3][3] = {{c + ux * ux * C, ux * uy * C - uz * s, ux * uz * C + uy * s},
                         {uy * ux * C + uz * s, c + uy * uy * C, uy * uz * C - ux * s},
                         {uz * ux * C - uy * s, uz * uy * C + ux * s, c + uz * uz * C}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) x.r[i][j] = r[i][j];
  x.t = t;
  return x;
}

// The target residue a source residue (chain, number) was matched to, or -1.
int matched_number(const ResidueMatch& m, int source_seqid) {
  for (const auto& [i, j] : m.pairs)
    if (m.source[i].seqid == source_seqid) return m.target[j].seqid;
  return -1;
}

int biopython_score(const std::string& a, const std::string& b, const ResidueMatchingOptions& o) {
  const test::CommandResult r =
      test::run({test::python3(), reference_script("sequence_alignment.py"), "score", a, b, std::to_string(o.gap_open),
                 std::to_string(o.gap_extend), o.free_end_gaps ? "1" : "0"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return std::stoi(r.out);
}

std::string sequence_of(const Structure& s) {
  std::string seq;
  for (const PolymerResidue& r : polymer_residues(s)) seq += r.code;
  return seq;
}

}  // namespace

TEST(Alignment, AdkOpenOntoClosedMatchesBiopython) {
  const Structure open = first_model("adk/adk_open.pdb");
  const Structure closed = first_model("adk/adk_closed.pdb");
  for (AlignmentAtoms atoms : {AlignmentAtoms::Backbone, AlignmentAtoms::CA, AlignmentAtoms::Heavy}) {
    AlignmentOptions o;
    o.atoms = atoms;
    const Alignment al = align(open, closed, o);
    EXPECT_FALSE(al.by_sequence);
    EXPECT_EQ(al.matched_residues, 214);
    ASSERT_EQ(al.chains.size(), 1u);
    EXPECT_EQ(al.chains[0].identical, 214);
    if (atoms == AlignmentAtoms::Backbone) {
      EXPECT_EQ(al.matched_atoms, 4 * 214);  // C-terminal OT1 as O
    } else if (atoms == AlignmentAtoms::CA) {
      EXPECT_EQ(al.matched_atoms, 214);
    }
    EXPECT_GT(al.rmsd, 3.0);  // the hinge motion of adenylate kinase
    expect_matches_biopython(open, closed, al, std::string("adk_open_closed_") + to_string(atoms));
  }
}

TEST(Alignment, TimLoopDeletionMutantIsMatchedBySequence) {
  // 4rcx is T. vaginalis TIM with loop 3 deleted; its numbering runs 67 -> 72 where 3qsr
  // (the same protein) runs on, so residues with equal numbers differ after 67.
  const Structure wild = first_model("tim/3qsr.pdb");
  const Structure mutant = first_model("tim/4rcx.pdb");
  const ResidueMatch m = match_residues(wild, mutant);
  ASSERT_EQ(m.chains.size(), 1u);
  EXPECT_TRUE(m.chains[0].by_sequence);
  EXPECT_LT(m.chains[0].numbering_agreement, 0.5);
  EXPECT_EQ(matched_number(m, 67), 67);    // T before the deletion
  EXPECT_EQ(matched_number(m, 81), 75);    // M of "TVPMIK", 3qsr 78-83 = 4rcx 72-77
  EXPECT_EQ(matched_number(m, 99), 93);    // D before 4rcx's unresolved 94-100
  EXPECT_EQ(matched_number(m, 107), 101);  // F after it
  EXPECT_EQ(matched_number(m, 251), 245);  // C-terminal S
  EXPECT_EQ(matched_number(m, 70), -1);    // inside the deleted loop
  EXPECT_EQ(m.chains[0].identical, m.chains[0].matched);  // same protein: every pair identical
  EXPECT_GT(m.chains[0].matched, 225);

  const Alignment al = align(wild, mutant);
  EXPECT_TRUE(al.by_sequence);
  EXPECT_EQ(al.matched_residues, m.chains[0].matched);
  expect_matches_biopython(wild, mutant, al, "tim_3qsr_4rcx_backbone");
  AlignmentOptions heavy;
  heavy.atoms = AlignmentAtoms::Heavy;
  expect_matches_biopython(wild, mutant, align(wild, mutant, heavy), "tim_3qsr_4rcx_heavy");
  // Same numbering (3qsr and 4o4v, same species): matched by number.
  EXPECT_FALSE(align(wild, first_model("tim/4o4v.pdb")).by_sequence);
}

TEST(Alignment, DistantTimHomologuesMatchBiopython) {
  // L. mexicana vs C. reinhardtii TIM: about half the same-numbered residues agree.
  const Structure a = first_model("tim/1if2.pdb");
  const Structure b = first_model("tim/4mkn.pdb");
  const Alignment al = align(a, b);
  EXPECT_TRUE(al.by_sequence);
  EXPECT_GT(al.matched_residues, 230);
  EXPECT_LT(al.rmsd, 2.0);
  expect_matches_biopython(a, b, al, "tim_1if2_4mkn_backbone");
}

TEST(Alignment, CalbCrystalOntoMdFrame) {
  const Structure crystal = first_model("calb/1tca.pdb");
  const Structure md = first_model("calb/1tca_md_frame2050.pdb");
  const Alignment al = align(crystal, md);
  ASSERT_EQ(al.chains.size(), 1u);
  EXPECT_EQ(al.chains[0].source_chain, "A");
  EXPECT_EQ(al.chains[0].target_chain, "X");
  EXPECT_EQ(al.matched_residues, 317);
  EXPECT_EQ(al.matched_atoms, 4 * 317);
  expect_matches_biopython(crystal, md, al, "calb_crystal_md_backbone");
  AlignmentOptions heavy;
  heavy.atoms = AlignmentAtoms::Heavy;
  const Alignment h = align(crystal, md, heavy);
  std::size_t renamed = 0;
  for (const auto& [i, j] : h.atom_pairs) {
    ASSERT_FALSE(md.atoms[j].hydrogen);
    ASSERT_EQ(crystal.atoms[i].seqid, md.atoms[j].seqid);
    ASSERT_EQ(crystal.atoms[i].element, md.atoms[j].element);
    renamed += crystal.atoms[i].name != md.atoms[j].name;  // ILE CD1 = CD, O/OXT = O1/O2 (GROMOS)
  }
  EXPECT_LT(renamed, 40u);
  EXPECT_GT(h.matched_atoms, 2250);  // 2324 heavy atoms in the crystal
  expect_matches_biopython(crystal, md, h, "calb_crystal_md_heavy");
}

TEST(Alignment, RigidlyMovedCopyRecoversTheTransform) {
  const Structure s = first_model("calb/1tca.pdb");
  const RigidTransform x = axis_angle({1, 2, 3}, 0.7f, {12.5f, -7.0f, 30.0f});
  const Structure moved = transformed(s, x);
  const Alignment al = align(s, moved);
  EXPECT_LT(al.rmsd, 1e-3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(al.source_to_target.r[i][j], x.r[i][j], 1e-4);
  EXPECT_LT(norm(al.source_to_target.t - x.t), 1e-3f);
  // And back: moved onto the original gives the inverse.
  const Alignment back = align(moved, s);
  const RigidTransform inv = x.inverse();
  EXPECT_LT(back.rmsd, 1e-3);
  EXPECT_LT(norm(back.source_to_target.t - inv.t), 1e-3f);
  // All atoms, not only the aligned ones, land on the target.
  const Structure aligned = transformed(s, al.source_to_target);
  for (std::size_t i = 0; i < s.atoms.size(); ++i) ASSERT_LT(norm(aligned.atoms[i].position - moved.atoms[i].position), 2e-3f);
}

TEST(Alignment, MirrorImageGivesAProperRotation) {
  const Structure s = first_model("calb/1tca.pdb");
  Structure mirror = s;
  for (Atom& a : mirror.atoms) a.position.x = -a.position.x;
  const Alignment al = align(s, mirror);
  EXPECT_NEAR(det(al.source_to_target), 1.0, 1e-4);
  EXPECT_GT(al.rmsd, 1.0);  // a chiral molecule cannot be rotated onto its mirror image
  // Kabsch on a planar point set and its reflection in that plane: the rotation is exact.
  const std::vector<Vec3> flat = {{0, 0, 0}, {3, 0, 0}, {0, 2, 0}, {1, 1, 0}};
  std::vector<Vec3> reflected;
  for (const Vec3& p : flat) reflected.push_back({p.x, p.y, -p.z});
  double rmsd = -1;
  const RigidTransform k = kabsch(flat, reflected, &rmsd);
  EXPECT_NEAR(det(k), 1.0, 1e-5);
  EXPECT_LT(rmsd, 1e-6);
}

TEST(Alignment, FewerThanThreeMatchedAtomsIsAnError) {
  const Structure full = first_model("calb/1tca.pdb");
  Structure two = full;
  two.atoms.clear();
  for (const Atom& a : full.atoms)
    if (a.name == "CA" && a.seqid <= 2) two.atoms.push_back(a);
  ASSERT_EQ(two.atoms.size(), 2u);
  AlignmentOptions ca;
  ca.atoms = AlignmentAtoms::CA;
  two.path = "two_calphas.pdb";
  try {
    align(two, full, ca);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("two_calphas.pdb"), std::string::npos) << e.what();
    EXPECT_NE(e.where().find(full.path), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("only 2"), std::string::npos) << e.what();
  }
  // Only ligands: nothing to match at all.
  StructureOptions wet;
  wet.keep_waters = true;
  Structure waters = read_structures(test::data("tim/4o4v.pdb"), wet)[0];
  std::vector<Atom> hoh;
  for (const Atom& a : waters.atoms) if (a.residue == "HOH") hoh.push_back(a);
  waters.atoms = hoh;
  EXPECT_THROW(align(waters, full), InputError);
  // Three are enough.
  Structure three = two;
  for (const Atom& a : full.atoms) if (a.name == "CA" && a.seqid == 3) three.atoms.push_back(a);
  EXPECT_EQ(align(three, full, ca).matched_atoms, 3);
}

TEST(Alignment, AtomSetNames) {
  EXPECT_EQ(parse_alignment_atoms("backbone"), AlignmentAtoms::Backbone);
  EXPECT_EQ(parse_alignment_atoms("CA"), AlignmentAtoms::CA);
  EXPECT_EQ(parse_alignment_atoms("Heavy"), AlignmentAtoms::Heavy);
  try {
    parse_alignment_atoms("sidechain", "--align-atoms");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "--align-atoms");
    EXPECT_NE(e.problem().find("backbone, ca or heavy"), std::string::npos);
  }
}

TEST(RigidTransform, InverseAndComposition) {
  const RigidTransform a = axis_angle({0.3f, -1, 0.2f}, 2.1f, {1, 2, 3});
  const RigidTransform b = axis_angle({1, 1, 0}, -0.4f, {-5, 0.5f, 7});
  const Vec3 p(3.5f, -2.0f, 10.0f);
  EXPECT_LT(norm(a.apply_inverse(a.apply(p)) - p), 1e-4f);
  EXPECT_LT(norm(a.inverse().apply(a.apply(p)) - p), 1e-4f);
  EXPECT_LT(norm((a * b).apply(p) - a.apply(b.apply(p))), 1e-4f);
  EXPECT_LT(norm((a * a.inverse()).apply(p) - p), 1e-4f);
  EXPECT_NEAR(det(a * b), 1.0, 1e-5);
}

TEST(SequenceAlignment, Blosum62IsBiopythonsTable) {
  const std::string letters = "ARNDCQEGHILKMFPSTWYVBZX";
  const test::CommandResult r = test::run({test::python3(), reference_script("sequence_alignment.py"), "matrix", letters});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::istringstream in(r.out);
  for (char a : letters)
    for (char b : letters) {
      int v = 0;
      ASSERT_TRUE(bool(in >> v));
      EXPECT_EQ(blosum62(a, b), v) << a << b;
    }
}

TEST(SequenceAlignment, ScoresMatchBiopythonAndDeletionsAreFound) {
  const std::string calb = sequence_of(first_model("calb/1tca.pdb"));
  ASSERT_EQ(calb.size(), 317u);
  // Identical sequences align on the diagonal.
  const SequenceAlignment same = align_sequences(calb, calb);
  ASSERT_EQ(same.pairs.size(), calb.size());
  for (std::size_t i = 0; i < same.pairs.size(); ++i) EXPECT_EQ(same.pairs[i], std::make_pair(int(i), int(i)));
  EXPECT_EQ(same.identities, 317);
  // Five residues deleted in the middle and a point mutation: every other residue found.
  std::string cut = calb.substr(0, 150) + calb.substr(155);
  cut[200] = cut[200] == 'W' ? 'A' : 'W';
  const SequenceAlignment del = align_sequences(calb, cut);
  ASSERT_EQ(del.pairs.size(), cut.size());
  for (const auto& [i, j] : del.pairs) EXPECT_EQ(i, j < 150 ? j : j + 5);

  ResidueMatchingOptions strict;
  strict.free_end_gaps = false;
  std::mt19937 rng(11);
  std::string random_a, random_b;
  for (int i = 0; i < 60; ++i) random_a += "ARNDCQEGHILKMFPSTWYV"[rng() % 20];
  for (int i = 0; i < 45; ++i) random_b += "ARNDCQEGHILKMFPSTWYV"[rng() % 20];
  const std::vector<std::pair<std::string, std::string>> cases = {
      {calb, cut},
      {sequence_of(first_model("tim/3qsr.pdb")), sequence_of(first_model("tim/4rcx.pdb"))},
      {sequence_of(first_model("tim/1if2.pdb")), sequence_of(first_model("tim/4mkn.pdb"))},
      {sequence_of(first_model("tim/3pvf.pdb")), sequence_of(first_model("tim/4y8f.pdb"))},
      {random_a, random_b},
      {"HEAGAWGHEE", "PAWHEAE"}};
  for (const auto& [a, b] : cases) {
    for (const ResidueMatchingOptions& o : {ResidueMatchingOptions{}, strict}) {
      const SequenceAlignment al = align_sequences(a, b, o);
      EXPECT_EQ(al.score, biopython_score(a, b, o)) << a.substr(0, 20) << " / " << b.substr(0, 20);
      // The reported score is the score of the reported pairs and gaps.
      int score = 0, gaps_open = 0, gaps_ext = 0;
      for (std::size_t k = 0; k < al.pairs.size(); ++k) {
        score += blosum62(a[al.pairs[k].first], b[al.pairs[k].second]);
        if (k == 0) continue;
        for (int d : {al.pairs[k].first - al.pairs[k - 1].first - 1, al.pairs[k].second - al.pairs[k - 1].second - 1})
          if (d > 0) { ++gaps_open; gaps_ext += d - 1; }
      }
      if (o.free_end_gaps) {
        EXPECT_EQ(al.score, score - gaps_open * o.gap_open - gaps_ext * o.gap_extend);
      }
    }
  }
}

TEST(Alignment, SourceAndTargetSwappedGiveTheSameRmsd) {
  // Homologues whose numbering differs are matched by sequence; swapping the roles must pair
  // the same residues (zinc fingers 1zaa1/2drp1 once gave 3.23 vs 1.47 Å).
  for (auto [a, b] : {std::pair{"zinc_fingers/1zaa1.pdb", "zinc_fingers/2drp1.pdb"},
                      std::pair{"zinc_fingers/1ard.pdb", "zinc_fingers/5znf.pdb"},
                      std::pair{"tim/3qsr.pdb", "tim/4rcx.pdb"}}) {
    const Structure s = surfdiff::read_structures(surfdiff::test::data(a)).at(0);
    const Structure t = surfdiff::read_structures(surfdiff::test::data(b)).at(0);
    const Alignment st = align(s, t), ts = align(t, s);
    EXPECT_EQ(st.matched_atoms, ts.matched_atoms) << a << " " << b;
    EXPECT_NEAR(st.rmsd, ts.rmsd, 1e-4) << a << " " << b;
  }
}
