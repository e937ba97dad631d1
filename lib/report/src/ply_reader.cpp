// A PLY reader for every property layout the toolkit meets (see ply_reader.hpp).
#include "probgrasp/report/ply_reader.hpp"

#include <cstring>
#include <fstream>
#include <sstream>

#include "probgrasp/core/error.hpp"

namespace probgrasp::report {
namespace {

enum class Scalar { I8, U8, I16, U16, I32, U32, F32, F64 };

bool parseScalar(const std::string& t, Scalar& s) {
  static const std::pair<const char*, Scalar> names[] = {
      {"char", Scalar::I8},   {"int8", Scalar::I8},     {"uchar", Scalar::U8},   {"uint8", Scalar::U8},
      {"short", Scalar::I16}, {"int16", Scalar::I16},   {"ushort", Scalar::U16}, {"uint16", Scalar::U16},
      {"int", Scalar::I32},   {"int32", Scalar::I32},   {"uint", Scalar::U32},   {"uint32", Scalar::U32},
      {"float", Scalar::F32}, {"float32", Scalar::F32}, {"double", Scalar::F64}, {"float64", Scalar::F64}};
  for (const auto& [n, v] : names)
    if (t == n) {
      s = v;
      return true;
    }
  return false;
}

size_t scalarBytes(Scalar s) {
  switch (s) {
    case Scalar::I8:
    case Scalar::U8:
      return 1;
    case Scalar::I16:
    case Scalar::U16:
      return 2;
    case Scalar::I32:
    case Scalar::U32:
    case Scalar::F32:
      return 4;
    case Scalar::F64:
      return 8;
  }
  return 0;
}

double decode(Scalar s, const char* p) {
  switch (s) {
    case Scalar::I8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case Scalar::U8: {
      std::uint8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case Scalar::I16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case Scalar::U16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case Scalar::I32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case Scalar::U32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case Scalar::F32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case Scalar::F64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
  }
  return 0;
}

struct Property {
  std::string name;
  Scalar type = Scalar::F32;
  bool list = false;
  Scalar count_type = Scalar::U8;
};
struct Element {
  std::string name;
  size_t count = 0;
  std::vector<Property> props;
};

/// Reads one value (binary or ASCII) from the stream.
double readValue(std::istream& in, bool ascii, Scalar s, const std::string& src, const std::string& where) {
  if (ascii) {
    double v;
    if (!(in >> v)) throwDataError(src, where, "truncated or non-numeric value");
    return v;
  }
  char buf[8];
  if (!in.read(buf, static_cast<std::streamsize>(scalarBytes(s)))) throwDataError(src, where, "truncated file");
  return decode(s, buf);
}

}  // namespace

PlyData readPly(const std::filesystem::path& path) {
  const std::string src = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throwDataError(src, "", "cannot open");
  std::string line;
  std::getline(in, line);
  if (line != "ply" && line != "ply\r") throwDataError(src, "header", "not a PLY file (no 'ply' magic)");
  bool ascii = false, end = false;
  std::vector<Element> elements;
  size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string w;
    ss >> w;
    const std::string where = "header line " + std::to_string(lineno);
    if (w == "format") {
      std::string f;
      ss >> f;
      if (f == "ascii")
        ascii = true;
      else if (f != "binary_little_endian")
        throwDataError(src, where, "unsupported PLY format '" + f + "'");
    } else if (w == "element") {
      Element e;
      if (!(ss >> e.name >> e.count)) throwDataError(src, where, "malformed element line");
      elements.push_back(e);
    } else if (w == "property") {
      if (elements.empty()) throwDataError(src, where, "property before any element");
      Property p;
      std::string t;
      ss >> t;
      if (t == "list") {
        std::string ct, it;
        ss >> ct >> it >> p.name;
        p.list = true;
        if (!parseScalar(ct, p.count_type) || !parseScalar(it, p.type))
          throwDataError(src, where, "unknown list types '" + ct + " " + it + "'");
      } else {
        ss >> p.name;
        if (!parseScalar(t, p.type)) throwDataError(src, where, "unknown property type '" + t + "'");
      }
      elements.back().props.push_back(p);
    } else if (w == "end_header") {
      end = true;
      break;
    }
  }
  if (!end) throwDataError(src, "header", "no end_header");

  PlyData out;
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face";
    std::vector<std::vector<float>*> columns;
    if (is_vertex) {
      out.vertex_count = e.count;
      for (const Property& p : e.props) {
        if (p.list) throwDataError(src, "vertex." + p.name, "list properties on vertices are not supported");
        out.vertex_properties.push_back(p.name);
        auto& col = out.vertex[p.name];
        col.resize(e.count);
        columns.push_back(&col);
      }
    }
    std::vector<std::uint32_t> poly;
    for (size_t i = 0; i < e.count; ++i) {
      const std::string where = e.name + " " + std::to_string(i);
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        if (!p.list) {
          const double v = readValue(in, ascii, p.type, src, where);
          if (is_vertex) (*columns[k])[i] = static_cast<float>(v);
          continue;
        }
        const double nd = readValue(in, ascii, p.count_type, src, where);
        if (!(nd >= 0) || nd > 1e6) throwDataError(src, where, "bad list length");
        const auto n = static_cast<size_t>(nd);
        poly.clear();
        for (size_t j = 0; j < n; ++j) {
          const double idx = readValue(in, ascii, p.type, src, where);
          poly.push_back(static_cast<std::uint32_t>(idx));
        }
        if (is_face && (p.name == "vertex_indices" || p.name == "vertex_index")) {
          for (std::uint32_t idx : poly)
            if (idx >= out.vertex_count)
              throwDataError(src, where, "vertex index " + std::to_string(idx) + " out of range");
          for (size_t j = 2; j < poly.size(); ++j)
            out.triangles.insert(out.triangles.end(), {poly[0], poly[j - 1], poly[j]});
        }
      }
    }
  }
  return out;
}

}  // namespace probgrasp::report
