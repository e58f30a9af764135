// Rigid alignment: Kabsch superposition (Eigen SVD) on atoms matched through residue matching.
#include "nodes/alignment.hpp"

#include <Eigen/Dense>  // for Matrix3d, JacobiSVD

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "nodes/error.hpp"

namespace surfdiff {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Names that differ between force fields and the PDB for the same atom. The two C-terminal
// oxygens are equivalent; which one is called O is a convention of each file.
std::string canonical_atom_name(const std::string& residue, const std::string& name) {
  const bool amino_acid = residue.size() >= 3;  // nucleotide names have 1-2 letters
  if (!amino_acid) return name;
  if (name == "OT1" || name == "OC1" || name == "O1") return "O";  // CHARMM, GROMACS, GROMOS
  if (name == "OT2" || name == "OC2" || name == "O2") return "OXT";
  if (name == "CD" && residue == "ILE") return "CD1";  // CHARMM, GROMOS isoleucine
  return name;
}

bool selected(AlignmentAtoms mode, const std::string& name, bool same_residue_type) {
  const bool backbone = name == "N" || name == "CA" || name == "C" || name == "O";
  switch (mode) {
    case AlignmentAtoms::Backbone: return backbone;
    case AlignmentAtoms::CA: return name == "CA";
    case AlignmentAtoms::Heavy: return same_residue_type || backbone || name == "CB";
  }
  return false;
}

std::string describe(const Structure& s) {
  return s.model > 0 ? s.path + " (model " + std::to_string(s.model) + ")" : s.path;
}

}  // namespace

Vec3 RigidTransform::apply(const Vec3& p) const {
  return {r[0][0] * p.x + r[0][1] * p.y + r[0][2] * p.z + t.x,
          r[1][0] * p.x + r[1][1] * p.y + r[1][2] * p.z + t.y,
          r[2][0] * p.x + r[2][1] * p.y + r[2][2] * p.z + t.z};
}

Vec3 RigidTransform::apply_inverse(const Vec3& p) const {
  const Vec3 q = p - t;
  return {r[0][0] * q.x + r[1][0] * q.y + r[2][0] * q.z,
          r[0][1] * q.x + r[1][1] * q.y + r[2][1] * q.z,
          r[0][2] * q.x + r[1][2] * q.y + r[2][2] * q.z};
}

RigidTransform RigidTransform::inverse() const {
  RigidTransform inv;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) inv.r[i][j] = r[j][i];
  inv.t = -Vec3(inv.r[0][0] * t.x + inv.r[0][1] * t.y + inv.r[0][2] * t.z,
                inv.r[1][0] * t.x + inv.r[1][1] * t.y + inv.r[1][2] * t.z,
                inv.r[2][0] * t.x + inv.r[2][1] * t.y + inv.r[2][2] * t.z);
  return inv;
}

RigidTransform operator*(const RigidTransform& a, const RigidTransform& b) {
  RigidTransform c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += double(a.r[i][k]) * b.r[k][j];
      c.r[i][j] = float(s);
    }
  c.t = a.apply(b.t);
  return c;
}

AlignmentAtoms parse_alignment_atoms(const std::string& text, const std::string& option) {
  const std::string t = lower(text);
  if (t == "backbone") return AlignmentAtoms::Backbone;
  if (t == "ca") return AlignmentAtoms::CA;
  if (t == "heavy") return AlignmentAtoms::Heavy;
  throw InputError(option, "unknown atom set '" + text + "' (expected backbone, ca or heavy)");
}

const char* to_string(AlignmentAtoms atoms) {
  switch (atoms) {
    case AlignmentAtoms::Backbone: return "backbone";
    case AlignmentAtoms::CA: return "ca";
    case AlignmentAtoms::Heavy: return "heavy";
  }
  return "?";
}

RigidTransform kabsch(const std::vector<Vec3>& source, const std::vector<Vec3>& target, double* rmsd) {
  if (source.size() != target.size() || source.size() < 3)
    throw std::invalid_argument("kabsch: needs two equally long lists of at least 3 points");
  const double n = double(source.size());
  Eigen::Vector3d cs = Eigen::Vector3d::Zero(), ct = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    cs += Eigen::Vector3d(source[i].x, source[i].y, source[i].z);
    ct += Eigen::Vector3d(target[i].x, target[i].y, target[i].z);
  }
  cs /= n;
  ct /= n;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < source.size(); ++i) {
    const Eigen::Vector3d s = Eigen::Vector3d(source[i].x, source[i].y, source[i].z) - cs;
    const Eigen::Vector3d t = Eigen::Vector3d(target[i].x, target[i].y, target[i].z) - ct;
    h += s * t.transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d& u = svd.matrixU();
  const Eigen::Matrix3d& v = svd.matrixV();
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (v * u.transpose()).determinant() < 0 ? -1.0 : 1.0;  // no reflection
  const Eigen::Matrix3d r = v * d * u.transpose();
  const Eigen::Vector3d t = ct - r * cs;
  if (rmsd) {
    double sum = 0;
    for (std::size_t i = 0; i < source.size(); ++i) {
      const Eigen::Vector3d p = r * Eigen::Vector3d(source[i].x, source[i].y, source[i].z) + t;
      sum += (p - Eigen::Vector3d(target[i].x, target[i].y, target[i].z)).squaredNorm();
    }
    *rmsd = std::sqrt(sum / n);
  }
  RigidTransform x;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) x.r[i][j] = float(r(i, j));
  x.t = Vec3(float(t.x()), float(t.y()), float(t.z()));
  return x;
}

Alignment align(const Structure& source, const Structure& target, const AlignmentOptions& options) {
  const ResidueMatch match = match_residues(source, target, options.matching);
  Alignment out;
  out.chains = match.chains;
  out.by_sequence = match.by_sequence();
  out.matched_residues = int(match.pairs.size());
  for (const auto& [si, ti] : match.pairs) {
    const PolymerResidue& rs = match.source[si];
    const PolymerResidue& rt = match.target[ti];
    const bool same_type = rs.code == rt.code;
    std::map<std::string, int> t_atoms;
    for (int k : rt.atoms) {
      const Atom& a = target.atoms[k];
      if (!a.hydrogen) t_atoms.emplace(canonical_atom_name(rt.name, a.name), k);
    }
    std::set<std::string> used;
    for (int k : rs.atoms) {
      const Atom& a = source.atoms[k];
      if (a.hydrogen) continue;
      const std::string name = canonical_atom_name(rs.name, a.name);
      if (!selected(options.atoms, name, same_type) || used.count(name)) continue;
      const auto it = t_atoms.find(name);
      if (it == t_atoms.end()) continue;
      used.insert(name);
      out.atom_pairs.emplace_back(k, it->second);
    }
  }
  out.matched_atoms = int(out.atom_pairs.size());
  if (out.matched_atoms < 3)
    throw InputError(describe(source) + " and " + describe(target),
                     "only " + std::to_string(out.matched_atoms) + " matched " + to_string(options.atoms) +
                         " atoms in " + std::to_string(out.matched_residues) +
                         " matched residues; the alignment needs at least 3");
  std::vector<Vec3> ps, pt;
  ps.reserve(out.atom_pairs.size());
  pt.reserve(out.atom_pairs.size());
  for (const auto& [i, j] : out.atom_pairs) {
    ps.push_back(source.atoms[i].position);
    pt.push_back(target.atoms[j].position);
  }
  out.source_to_target = kabsch(ps, pt, &out.rmsd);
  return out;
}

Structure transformed(const Structure& s, const RigidTransform& x) {
  Structure out = s;
  for (Atom& a : out.atoms) a.position = x.apply(a.position);
  return out;
}

}  // namespace surfdiff
