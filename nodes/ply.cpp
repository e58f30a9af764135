#include "nodes/ply.hpp"

#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "nodes/atomic_file.hpp"
#include "nodes/error.hpp"

namespace surfdiff {

const PlyProperty* PlyData::vertex_property(const std::string& name) const {
  for (const PlyProperty& p : vertex_properties)
    if (p.name == name) return &p;
  return nullptr;
}
const PlyProperty* PlyData::face_property(const std::string& name) const {
  for (const PlyProperty& p : face_properties)
    if (p.name == name) return &p;
  return nullptr;
}

namespace {

// The binary body is built in memory and written at once: a stream write per value took 14-16 ms
// for a CALB pair's mapped.ply (870k values), the buffer and one write 4.7 ms.
template <class T>
void put(std::string& body, T v) {
  body.append(reinterpret_cast<const char*>(&v), sizeof(T));  // x86-64 and aarch64 are little endian
}

}  // namespace

void write_ply(const std::string& path, const PlyData& d) {
  const Mesh& m = d.mesh;
  const std::size_t nv = m.positions.size(), nf = m.triangles.size();
  const bool normals = m.normals.size() == nv && nv > 0;
  for (const PlyProperty& p : d.vertex_properties)
    if (p.values.size() != nv) throw InputError(path, "vertex property " + p.name + " has the wrong size");
  for (const PlyProperty& p : d.face_properties)
    if (p.values.size() != nf) throw InputError(path, "face property " + p.name + " has the wrong size");
  const bool colours = !d.vertex_colours.empty();
  if (colours && d.vertex_colours.size() != nv) throw InputError(path, "vertex colours have the wrong size");

  AtomicFile file(path);
  std::ostream& out = file.stream();
  out << "ply\nformat binary_little_endian 1.0\ncomment written by surfdiff\n";
  for (const std::string& c : d.comments) out << "comment " << c << "\n";
  out << "element vertex " << nv << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out << "property float nx\nproperty float ny\nproperty float nz\n";
  for (const PlyProperty& p : d.vertex_properties) out << "property float " << p.name << "\n";
  if (colours) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out << "element face " << nf << "\nproperty list uchar int vertex_indices\n";
  for (const PlyProperty& p : d.face_properties) out << "property float " << p.name << "\n";
  out << "end_header\n";
  const std::size_t vertex_bytes = 4 * (3 + (normals ? 3 : 0) + d.vertex_properties.size()) + (colours ? 3 : 0);
  const std::size_t face_bytes = 1 + 3 * 4 + 4 * d.face_properties.size();
  std::string body;
  body.reserve(nv * vertex_bytes + nf * face_bytes);
  for (std::size_t v = 0; v < nv; ++v) {
    put(body, m.positions[v].x), put(body, m.positions[v].y), put(body, m.positions[v].z);
    if (normals) put(body, m.normals[v].x), put(body, m.normals[v].y), put(body, m.normals[v].z);
    for (const PlyProperty& p : d.vertex_properties) put(body, p.values[v]);
    if (colours) put(body, d.vertex_colours[v][0]), put(body, d.vertex_colours[v][1]), put(body, d.vertex_colours[v][2]);
  }
  for (std::size_t f = 0; f < nf; ++f) {
    put(body, std::uint8_t(3));
    for (std::uint32_t idx : m.triangles[f]) put(body, std::int32_t(idx));
    for (const PlyProperty& p : d.face_properties) put(body, p.values[f]);
  }
  out.write(body.data(), std::streamsize(body.size()));
  file.commit();
}

namespace {

struct PropertySpec {
  std::string name, type, count_type;  // count_type non-empty for lists
};
struct ElementSpec {
  std::string name;
  std::size_t count = 0;
  std::vector<PropertySpec> properties;
};

std::size_t type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

double decode(const char* p, const std::string& t) {
  if (t == "char" || t == "int8") return double(*reinterpret_cast<const std::int8_t*>(p));
  if (t == "uchar" || t == "uint8") return double(*reinterpret_cast<const std::uint8_t*>(p));
  std::int16_t s; std::uint16_t us; std::int32_t i; std::uint32_t ui; float f; double d;
  if (t == "short" || t == "int16") return std::memcpy(&s, p, 2), double(s);
  if (t == "ushort" || t == "uint16") return std::memcpy(&us, p, 2), double(us);
  if (t == "int" || t == "int32") return std::memcpy(&i, p, 4), double(i);
  if (t == "uint" || t == "uint32") return std::memcpy(&ui, p, 4), double(ui);
  if (t == "float" || t == "float32") return std::memcpy(&f, p, 4), double(f);
  return std::memcpy(&d, p, 8), d;
}

}  // namespace

PlyData read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open PLY file");
  std::string line;
  std::getline(in, line);
  if (line != "ply" && line != "ply\r") throw InputError(path, "not a PLY file");
  bool binary = false;
  std::vector<ElementSpec> elements;
  PlyData d;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string f;
      ls >> f;
      if (f == "binary_little_endian") binary = true;
      else if (f != "ascii") throw InputError(path, "unsupported PLY format " + f);
    } else if (word == "comment") {
      d.comments.push_back(line.size() > 8 ? line.substr(8) : "");
    } else if (word == "element") {
      ElementSpec e;
      ls >> e.name >> e.count;
      elements.push_back(e);
    } else if (word == "property") {
      if (elements.empty()) throw InputError(path, "property before any element");
      PropertySpec p;
      std::string t;
      ls >> t;
      if (t == "list") ls >> p.count_type >> p.type >> p.name;
      else p.type = t, ls >> p.name;
      if (!type_size(p.type) || (!p.count_type.empty() && !type_size(p.count_type)))
        throw InputError(path, "unknown PLY property type in: " + line);
      elements.back().properties.push_back(p);
    } else if (word == "end_header") {
      break;
    }
  }
  if (!in) throw InputError(path, "PLY header has no end_header");

  auto read_scalar = [&](const std::string& type) -> double {
    if (binary) {
      char buf[8];
      if (!in.read(buf, std::streamsize(type_size(type)))) throw InputError(path, "truncated PLY data");
      return decode(buf, type);
    }
    double v;
    if (!(in >> v)) throw InputError(path, "truncated or malformed PLY data");
    return v;
  };

  for (const ElementSpec& e : elements) {
    const bool vertex = e.name == "vertex", face = e.name == "face";
    std::vector<PlyProperty>* extra = vertex ? &d.vertex_properties : (face ? &d.face_properties : nullptr);
    std::vector<int> slot(e.properties.size(), -1);
    if (extra)
      for (std::size_t p = 0; p < e.properties.size(); ++p) {
        const std::string& n = e.properties[p].name;
        const bool builtin = vertex ? (n == "x" || n == "y" || n == "z" || n == "nx" || n == "ny" || n == "nz")
                                    : n == "vertex_indices" || n == "vertex_index";
        if (!builtin && e.properties[p].count_type.empty()) {
          slot[p] = int(extra->size());
          extra->push_back({n, std::vector<float>(e.count)});
        }
      }
    bool has_normals = false;
    for (const PropertySpec& p : e.properties) has_normals |= p.name == "nx";
    if (vertex) {
      d.mesh.positions.resize(e.count);
      if (has_normals) d.mesh.normals.resize(e.count);
    }
    if (face) d.mesh.triangles.reserve(e.count);
    for (std::size_t i = 0; i < e.count; ++i) {
      for (std::size_t p = 0; p < e.properties.size(); ++p) {
        const PropertySpec& ps = e.properties[p];
        if (!ps.count_type.empty()) {
          const auto n = std::size_t(read_scalar(ps.count_type));
          std::vector<std::uint32_t> idx(n);
          for (auto& v : idx) v = std::uint32_t(read_scalar(ps.type));
          if (face) {
            if (n < 3) throw InputError(path, "face with fewer than 3 vertices");
            for (std::size_t t = 1; t + 1 < n; ++t) d.mesh.triangles.push_back({idx[0], idx[t], idx[t + 1]});
          }
          continue;
        }
        const float v = float(read_scalar(ps.type));
        if (vertex) {
          if (ps.name == "x") d.mesh.positions[i].x = v;
          else if (ps.name == "y") d.mesh.positions[i].y = v;
          else if (ps.name == "z") d.mesh.positions[i].z = v;
          else if (ps.name == "nx") d.mesh.normals[i].x = v;
          else if (ps.name == "ny") d.mesh.normals[i].y = v;
          else if (ps.name == "nz") d.mesh.normals[i].z = v;
        }
        if (slot[p] >= 0) (*extra)[std::size_t(slot[p])].values[i] = v;
      }
    }
  }
  for (const Triangle& t : d.mesh.triangles)
    for (std::uint32_t v : t)
      if (v >= d.mesh.positions.size()) throw InputError(path, "face index out of range");
  return d;
}

}  // namespace surfdiff
