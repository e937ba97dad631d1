#include "ply_declared_size.hpp"

#include <cctype>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "probgrasp/core/error.hpp"

namespace probgrasp::geometry::detail {
namespace {

// Bytes of a PLY scalar type (both the 1.0 names and the sized aliases); 0 = unknown.
int typeBytes(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

struct Element {
  std::string name;
  double count = 0;
  double min_bytes = 0;  ///< per element
  int properties = 0;
  std::vector<std::string> names;  ///< of the properties
  std::vector<bool> lists;         ///< per property: a list (count, then that many values)
};

}  // namespace

void refusePlyCountsBeyondFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  // assimp's PLY loader takes the magic in any case ("pLy" too), so this check must as well.
  if (!std::getline(in, line) || line.size() < 3) return;
  for (int k = 0; k < 3; ++k)
    if (std::tolower(static_cast<unsigned char>(line[k])) != "ply"[k]) return;
  bool ascii = false;
  std::vector<Element> elements;
  bool ended = false;
  // The header is text; 64 kB of it is already far more than any real file has.
  while (std::getline(in, line) && in.tellg() < (1 << 16)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "end_header") {
      ended = true;
      break;
    }
    if (key == "format") {
      std::string f;
      words >> f;
      ascii = f == "ascii";
    } else if (key == "element") {
      Element e;
      std::string count;
      words >> e.name >> count;
      try {
        size_t used = 0;
        e.count = std::stod(count, &used);
        if (used != count.size() || !(e.count >= 0)) throw std::invalid_argument(count);
      } catch (const std::exception&) {
        throwDataError(path, "element " + e.name, "count '" + count + "' is not a non-negative number");
      }
      elements.push_back(e);
    } else if (key == "property" && !elements.empty()) {
      Element& e = elements.back();
      ++e.properties;
      std::string type, name;
      words >> type;
      std::string index_type;
      if (type == "list") words >> type >> index_type;  // the count's type: a list holds at least its count
      words >> name;
      e.names.push_back(name);
      e.lists.push_back(!index_type.empty());
      e.min_bytes += ascii ? 2 : typeBytes(type);
    } else if (!key.empty() && key != "comment" && key != "obj_info") {
      // assimp 5.2 reads past its buffers on some such headers (fuzz_mesh): only the PLY
      // keywords are accepted.
      throwDataError(path, "header", "unknown header line '" + line.substr(0, 40) + "'");
    }
  }
  // assimp 5.2's PLY reader never returns on a header without end_header (fuzz_mesh).
  if (!ended) throwDataError(path, "header", "no end_header line in the first 64 kB: not a complete PLY header");
  for (const Element& e : elements)
    if (e.name == "vertex")
      for (const char* axis : {"x", "y", "z"})
        if (std::find(e.names.begin(), e.names.end(), axis) == e.names.end())
          throwDataError(path, "element vertex", std::string("no property ") + axis);
  const double body = static_cast<double>(std::filesystem::file_size(path)) - static_cast<double>(in.tellg());
  double need = 0;
  for (const Element& e : elements) {
    // An element without properties still costs the reader one step per declared entry.
    need += e.count * std::max(e.min_bytes, 1.0);
    if (need > body + 1)
      throwDataError(path, "element " + e.name,
                     "the header declares " + std::to_string(static_cast<unsigned long long>(e.count)) +
                         " entries, more than the " + std::to_string(static_cast<long long>(body)) +
                         " bytes after the header can hold (truncated or corrupt file)");
  }
  if (ascii) {
    // assimp 5.2's ASCII PLY parser reads past its buffer on a NUL or other binary byte in
    // the data (SIGBUS, fuzz_mesh): ASCII data must be text.
    const std::streamoff start = in.tellg();
    char c;
    for (std::streamoff at = start; in.get(c); ++at) {
      const auto u = static_cast<unsigned char>(c);
      if (!(u == '\t' || u == '\n' || u == '\r' || (u >= 0x20 && u < 0x7f)))
        throwDataError(path, "data",
                       "byte " + std::to_string(at) + " (" + std::to_string(u) + ") is not text in an ASCII PLY");
    }
    in.clear();
    in.seekg(start);
    // One line per entry with exactly its values: assimp 5.2 reads past its buffer when a
    // list's count exceeds the values on the line (SIGBUS, fuzz_mesh).
    std::string row;
    size_t line_no = 0;
    for (const Element& e : elements) {
      for (double i = 0; i < e.count; ++i) {
        ++line_no;
        if (!std::getline(in, row)) return;  // fewer lines: assimp reports the short file
        std::istringstream values(row);
        std::string v;
        bool ok = true;
        for (size_t k = 0; k < e.lists.size() && ok; ++k) {
          ok = static_cast<bool>(values >> v);
          if (ok && e.lists[k]) {
            char* end = nullptr;
            const long n = std::strtol(v.c_str(), &end, 10);
            ok = *end == '\0' && n >= 0 && n <= 1000000;
            for (long j = 0; j < n && ok; ++j) ok = static_cast<bool>(values >> v);
          }
        }
        if (!ok || (values >> v))
          throwDataError(path, "element " + e.name,
                         "data line " + std::to_string(line_no) + " does not hold its " + e.name + "'s values");
      }
    }
    in.clear();
    in.seekg(start);
  }
}

}  // namespace probgrasp::geometry::detail
