// Dataset specs `KIND:PATH[?key=value&...]` (CLI.md) and the registry of openers.
#include "probgrasp/io/dataset_spec.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <mutex>

#include "probgrasp/core/error.hpp"
#include "probgrasp/io/directory_format.hpp"
#include "probgrasp/io/robi.hpp"

namespace fs = std::filesystem;

namespace probgrasp::io {
namespace {

std::string where(const DatasetSpec& spec) { return "dataset spec '" + spec.text + "'"; }

// A kind is a lower-case identifier; anything else before ':' is part of a path.
bool isKind(const std::string& s) {
  if (s.empty() || !std::islower(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::islower(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_';
  });
}

void parseQuery(const std::string& query, DatasetSpec& spec) {
  size_t start = 0;
  while (start <= query.size()) {
    const size_t amp = query.find('&', start);
    const std::string item = query.substr(start, amp == std::string::npos ? std::string::npos : amp - start);
    const size_t eq = item.find('=');
    if (item.empty() || eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw UsageError(where(spec) + ": parameter '" + item + "' is not of the form key=value");
    const std::string key = item.substr(0, eq);
    if (spec.params.count(key)) throw UsageError(where(spec) + ": parameter '" + key + "' given twice");
    spec.params[key] = item.substr(eq + 1);
    if (amp == std::string::npos) break;
    start = amp + 1;
  }
}

struct Registry {
  std::mutex mutex;
  std::map<std::string, DatasetOpener> openers;
  Registry() {
    // Built in here (not by static objects, which a static library may drop).
    openers["robi"] = [](const DatasetSpec& s) { return openRobi(s); };
    openers["dir"] = [](const DatasetSpec& s) { return openDirectory(s); };
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

std::string DatasetSpec::get(const std::string& key, const std::string& fallback) const {
  const auto it = params.find(key);
  return it == params.end() ? fallback : it->second;
}

int DatasetSpec::getInt(const std::string& key, int fallback) const {
  if (!has(key)) return fallback;
  const std::string& v = params.at(key);
  try {
    size_t used = 0;
    const long value = std::stol(v, &used);
    if (used != v.size() || value < INT32_MIN || value > INT32_MAX) throw std::invalid_argument(v);
    return static_cast<int>(value);
  } catch (const std::exception&) {
    throw UsageError(where(*this) + ": " + key + ": '" + v + "' is not an integer");
  }
}

double DatasetSpec::getDouble(const std::string& key, double fallback) const {
  if (!has(key)) return fallback;
  const std::string& v = params.at(key);
  try {
    size_t used = 0;
    const double value = std::stod(v, &used);
    if (used != v.size() || !std::isfinite(value)) throw std::invalid_argument(v);
    return value;
  } catch (const std::exception&) {
    throw UsageError(where(*this) + ": " + key + ": '" + v + "' is not a finite number");
  }
}

bool DatasetSpec::getBool(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  std::string v = params.at(key);
  std::transform(v.begin(), v.end(), v.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (v == "1" || v == "true" || v == "yes" || v == "on") return true;
  if (v == "0" || v == "false" || v == "no" || v == "off") return false;
  throw UsageError(where(*this) + ": " + key + ": '" + params.at(key) + "' is not a boolean (1|0|true|false)");
}

void DatasetSpec::allowOnly(std::initializer_list<const char*> allowed) const {
  for (const auto& kv : params) {
    const std::string& key = kv.first;  // not a structured binding: clang 15 cannot capture those
    const bool ok = std::any_of(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; });
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw UsageError(where(*this) + ": unknown parameter '" + key + "' for kind '" + kind +
                       "' (allowed: " + (list.empty() ? "none" : list) + ")");
    }
  }
}

std::string DatasetSpec::canonical() const {
  std::string s = kind + ":" + path;
  char sep = '?';
  for (const auto& [key, value] : params) {
    s += sep + key + "=" + value;
    sep = '&';
  }
  return s;
}

DatasetSpec parseDatasetSpec(const std::string& text) {
  DatasetSpec spec;
  spec.text = text;
  if (text.empty()) throw UsageError("dataset spec: empty (expected KIND:PATH[?key=value&...])");
  const size_t colon = text.find(':');
  std::string rest;
  if (colon != std::string::npos && isKind(text.substr(0, colon))) {
    spec.kind = text.substr(0, colon);
    rest = text.substr(colon + 1);
  } else {
    // A bare existing folder (optionally with ?params) is a `dir:` dataset.
    const size_t q = text.find('?');
    const std::string folder = text.substr(0, q);
    std::error_code ec;
    if (colon == 0) throw UsageError(where(spec) + ": empty kind (expected KIND:PATH, e.g. robi:ROOT/OBJECT/Scene_1)");
    if (!fs::is_directory(folder, ec))
      throw UsageError(where(spec) + ": neither KIND:PATH (kinds: robi, dir, synth, bag) nor an existing folder");
    spec.kind = "dir";
    rest = text;
  }
  const size_t q = rest.find('?');
  spec.path = rest.substr(0, q);
  if (q != std::string::npos) parseQuery(rest.substr(q + 1), spec);
  return spec;
}

void registerDatasetKind(const std::string& kind, DatasetOpener opener) {
  if (!isKind(kind)) throw UsageError("registerDatasetKind: '" + kind + "' is not a valid kind name");
  auto& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.openers[kind] = std::move(opener);
}

std::unique_ptr<Sequence> openDataset(const DatasetSpec& spec) {
  DatasetOpener opener;
  {
    auto& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    const auto it = r.openers.find(spec.kind);
    if (it == r.openers.end()) {
      std::string known;
      for (const auto& [k, o] : r.openers) known += (known.empty() ? "" : ", ") + k;
      throw UsageError(where(spec) + ": unknown dataset kind '" + spec.kind + "' (known: " + known + ")");
    }
    opener = it->second;
  }
  if (spec.path.empty()) throw UsageError(where(spec) + ": empty path after '" + spec.kind + ":'");
  return opener(spec);
}

std::unique_ptr<Sequence> openDataset(const std::string& spec) { return openDataset(parseDatasetSpec(spec)); }

}  // namespace probgrasp::io
