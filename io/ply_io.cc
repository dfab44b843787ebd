#include "io/ply_io.h"

#include <algorithm>
#include <cstring>
#include <sstream>

#include "io/atomic_file.h"
#include "io/text_io.h"

namespace sdslam {

Status WritePly(const std::string& path, const TriangleMesh& m) {
  const bool uv = m.UV.rows() == m.V.rows() && m.V.rows() > 0;
  std::string s = "ply\nformat ascii 1.0\ncomment sdslam mesh, metres\n";
  s += "element vertex " + std::to_string(m.V.rows()) + "\n";
  s += "property float x\nproperty float y\nproperty float z\n";
  if (uv) s += "property float s\nproperty float t\n";
  s += "element face " + std::to_string(m.F.rows()) + "\n";
  s += "property list uchar int vertex_indices\nend_header\n";
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (k) s += ' ';
      AppendFixed(&s, m.V(i, k), 7);
    }
    if (uv) {
      s += ' ';
      AppendFixed(&s, m.UV(i, 0), 7);
      s += ' ';
      AppendFixed(&s, m.UV(i, 1), 7);
    }
    s += '\n';
  }
  for (Eigen::Index f = 0; f < m.F.rows(); ++f)
    s += "3 " + std::to_string(m.F(f, 0)) + " " + std::to_string(m.F(f, 1)) + " " +
         std::to_string(m.F(f, 2)) + "\n";
  return WriteFileAtomic(path, s);
}

namespace {
struct Property {
  std::string name, type, count_type;  // count_type set for lists
};
int TypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}
double ReadBinary(const char* p, const std::string& t) {
  auto get = [&](auto v) {
    std::memcpy(&v, p, sizeof(v));
    return static_cast<double>(v);
  };
  if (t == "char" || t == "int8") return get(int8_t());
  if (t == "uchar" || t == "uint8") return get(uint8_t());
  if (t == "short" || t == "int16") return get(int16_t());
  if (t == "ushort" || t == "uint16") return get(uint16_t());
  if (t == "int" || t == "int32") return get(int32_t());
  if (t == "uint" || t == "uint32") return get(uint32_t());
  if (t == "float" || t == "float32") return get(float());
  return get(double());
}
}  // namespace

Status ReadPly(const std::string& path, TriangleMesh* mesh) {
  std::string data;
  SDSLAM_RETURN_IF_ERROR(ReadFileToString(path, &data));
  const size_t end = data.find("end_header");
  if (data.compare(0, 3, "ply") != 0 || end == std::string::npos)
    return Status::Error(path + ": not a PLY file (no 'ply' magic or no end_header)");
  size_t body = data.find('\n', end);
  if (body == std::string::npos) return Status::Error(path + ": truncated after end_header");
  ++body;
  std::istringstream header(data.substr(0, end));
  std::string line, format;
  long nv = -1, nf = -1;
  std::vector<Property> vprops, fprops;
  std::vector<Property>* current = nullptr;
  std::vector<std::pair<std::string, long>> elements;
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format")
      ls >> format;
    else if (word == "element") {
      std::string name;
      long n = -1;
      if (!(ls >> name >> n) || n < 0)
        return Status::Error(path + ": malformed element line '" + line + "'");
      elements.push_back({name, n});
      if (name == "vertex") {
        nv = n;
        current = &vprops;
      } else if (name == "face") {
        nf = n;
        current = &fprops;
      } else
        current = nullptr;
    } else if (word == "property" && current) {
      Property p;
      ls >> p.type;
      if (p.type == "list") ls >> p.count_type >> p.type;
      ls >> p.name;
      if (TypeSize(p.type) == 0 || (!p.count_type.empty() && TypeSize(p.count_type) == 0))
        return Status::Error(path + ": unknown property type in '" + line + "'");
      current->push_back(p);
    }
  }
  if (format != "ascii" && format != "binary_little_endian")
    return Status::Error(path + ": unsupported PLY format '" + format + "'");
  if (nv < 0 || nf < 0) return Status::Error(path + ": needs vertex and face elements");
  if (elements.empty() || elements[0].first != "vertex" || elements.size() < 2 ||
      elements[1].first != "face")
    return Status::Error(path + ": expected the vertex element first and the face element second");
  int ix = -1, iy = -1, iz = -1, is = -1, it = -1;
  for (int k = 0; k < static_cast<int>(vprops.size()); ++k) {
    const auto& n = vprops[k].name;
    if (n == "x")
      ix = k;
    else if (n == "y")
      iy = k;
    else if (n == "z")
      iz = k;
    else if (n == "s" || n == "u" || n == "texture_u")
      is = k;
    else if (n == "t" || n == "v" || n == "texture_v")
      it = k;
    if (!vprops[k].count_type.empty())
      return Status::Error(path + ": list vertex properties not supported");
  }
  if (ix < 0 || iy < 0 || iz < 0) return Status::Error(path + ": vertex element lacks x, y or z");
  if (fprops.size() != 1 || fprops[0].count_type.empty())
    return Status::Error(path +
                         ": face element must have exactly one list property (vertex_indices)");
  // The counts come from the header: check that the file can hold that much before sizing
  // anything by them (a header claiming two billion vertices must not allocate them).
  {
    const size_t available = data.size() - body;
    size_t vertex_bytes = 0, face_bytes = 0;
    if (format == "ascii") {
      vertex_bytes = 2 * vprops.size();  // "0 " per value at the least
      face_bytes = 8;                    // "3 0 1 2\n"
    } else {
      for (const auto& p : vprops) vertex_bytes += TypeSize(p.type);
      face_bytes = TypeSize(fprops[0].count_type) + 3 * TypeSize(fprops[0].type);
    }
    const double need =
        static_cast<double>(nv) * vertex_bytes + static_cast<double>(nf) * face_bytes;
    if (need > static_cast<double>(available))
      return Status::Error(path + ": the header announces " + std::to_string(nv) +
                           " vertices and " + std::to_string(nf) + " faces, but the file holds " +
                           std::to_string(available) + " bytes of data (truncated or corrupt)");
  }
  TriangleMesh m;
  m.V.resize(nv, 3);
  if (is >= 0 && it >= 0) m.UV.resize(nv, 2);
  m.F.resize(nf, 3);
  std::vector<double> vals(vprops.size());
  if (format == "ascii") {
    std::istringstream in(data.substr(body));
    for (long i = 0; i < nv; ++i) {
      for (auto& v : vals)
        if (!(in >> v))
          return Status::Error(path + ": truncated or malformed vertex " + std::to_string(i));
      m.V.row(i) << vals[ix], vals[iy], vals[iz];
      if (m.UV.rows()) m.UV.row(i) << vals[is], vals[it];
    }
    for (long f = 0; f < nf; ++f) {
      long n, a, b, c;
      if (!(in >> n >> a >> b >> c) || n != 3)
        return Status::Error(path + ": face " + std::to_string(f) +
                             " is not a triangle or is malformed");
      if (std::min({a, b, c}) < 0 || std::max({a, b, c}) >= nv)
        return Status::Error(path + ": face " + std::to_string(f) + ": vertex index out of range");
      m.F.row(f) << static_cast<int>(a), static_cast<int>(b), static_cast<int>(c);
    }
  } else {
    size_t off = body;
    int vsize = 0;
    for (const auto& p : vprops) vsize += TypeSize(p.type);
    if (data.size() < off + static_cast<size_t>(vsize) * nv)
      return Status::Error(path + ": truncated vertex data");
    for (long i = 0; i < nv; ++i) {
      for (size_t k = 0; k < vprops.size(); ++k) {
        vals[k] = ReadBinary(data.data() + off, vprops[k].type);
        off += TypeSize(vprops[k].type);
      }
      m.V.row(i) << vals[ix], vals[iy], vals[iz];
      if (m.UV.rows()) m.UV.row(i) << vals[is], vals[it];
    }
    const int cs = TypeSize(fprops[0].count_type), is_ = TypeSize(fprops[0].type);
    for (long f = 0; f < nf; ++f) {
      if (data.size() < off + cs + 3 * is_) return Status::Error(path + ": truncated face data");
      const double n = ReadBinary(data.data() + off, fprops[0].count_type);
      off += cs;
      if (n != 3) return Status::Error(path + ": face " + std::to_string(f) + " is not a triangle");
      for (int k = 0; k < 3; ++k, off += is_) {
        const double index = ReadBinary(data.data() + off, fprops[0].type);
        if (!(index >= 0 && index < static_cast<double>(nv)))
          return Status::Error(path + ": face " + std::to_string(f) +
                               ": vertex index out of range");
        m.F(f, k) = static_cast<int>(index);
      }
    }
  }
  if (!m.V.allFinite() || (m.UV.size() && !m.UV.allFinite()))
    return Status::Error(path + ": a vertex coordinate is not a finite number");
  *mesh = std::move(m);
  return Status::Ok();
}

}  // namespace sdslam
