// The force-closure table file: "PGFCLUT\0", uint32 version, uint32 header length, a JSON
// header, then n_angle x n_ratio float32 values (row-major [angle][ratio]); all integers
// and floats little endian. The header carries the grid, trials, friction angle, seed and
// an FNV-1a 64 checksum of the value bytes.
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/json_integer.hpp"
#include "probgrasp/stats/fc_lut.hpp"

namespace probgrasp::stats {
namespace {
constexpr char kMagic[8] = {'P', 'G', 'F', 'C', 'L', 'U', 'T', '\0'};
constexpr std::uint32_t kVersion = 1;

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

void putU32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

std::uint32_t getU32(const std::string& in, size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return v;
}

std::string valueBytes(const std::vector<float>& values) {
  std::string out;
  out.reserve(values.size() * 4);
  for (float f : values) {
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    putU32(out, u);
  }
  return out;
}

std::string hex64(std::uint64_t v) {
  std::ostringstream s;
  s << std::hex;
  s.width(16);
  s.fill('0');
  s << v;
  return s.str();
}
}  // namespace

nlohmann::json FcLut::header() const {
  const auto& p = params_;
  return {{"format", "probgrasp-fc-lut"},
          {"version", kVersion},
          {"what",
           "P(angle(g, d) <= friction angle) for g ~ N(mu, sigma^2 I), angle(mu, d) = angle axis, "
           "|mu|/sigma = ratio axis (thesis eq 102-106)"},
          {"angle_axis", {{"n", p.n_angle}, {"min_rad", 0.0}, {"max_rad", p.angle_max_rad}}},
          {"ratio_axis", {{"n", p.n_ratio}, {"min", p.ratio_max / p.n_ratio}, {"max", p.ratio_max}}},
          {"trials", p.trials},
          {"friction_angle_deg", p.friction_angle_deg},
          {"seed", p.seed},
          {"sampling", "common random numbers: one set of N(0, I) samples (seed, stream 0) for every node"},
          {"outside", 0.0},
          {"zero_ratio_limit", zero_limit_},
          {"value_type", "float32"},
          {"byte_order", "little"},
          {"layout", "row-major [angle][ratio]"},
          {"data_bytes", values_.size() * 4},
          {"data_fnv1a64", hex64(fnv1a64(valueBytes(values_)))}};
}

void FcLut::save(const std::filesystem::path& path) const {
  const std::string head = header().dump();
  std::string out(kMagic, kMagic + 8);
  putU32(out, kVersion);
  putU32(out, static_cast<std::uint32_t>(head.size()));
  out += head;
  out += valueBytes(values_);
  writeFileAtomically(path, out);
}

FcLut FcLut::load(const std::filesystem::path& path) {
  const std::string src = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throwDataError(src, "", "cannot open force-closure table");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 16 || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throwDataError(src, "magic", "not a probgrasp force-closure table (expected PGFCLUT)");
  const std::uint32_t version = getU32(bytes, 8);
  if (version != kVersion)
    throwDataError(
        src, "version",
        "unsupported version " + std::to_string(version) + " (this build reads " + std::to_string(kVersion) + ")");
  const std::uint32_t head_len = getU32(bytes, 12);
  if (head_len > bytes.size() - 16) throwDataError(src, "header", "truncated (file shorter than its header)");
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(bytes.substr(16, head_len));
  } catch (const nlohmann::json::exception& e) {
    throwDataError(src, "header", std::string("invalid JSON: ") + e.what());
  }
  FcLutParams p;
  std::string checksum;
  try {
    p.n_angle = jsonInteger<int>(h.at("angle_axis").at("n"), src, "angle_axis.n");
    p.angle_max_rad = h.at("angle_axis").at("max_rad").get<double>();
    p.n_ratio = jsonInteger<int>(h.at("ratio_axis").at("n"), src, "ratio_axis.n");
    p.ratio_max = h.at("ratio_axis").at("max").get<double>();
    p.trials = jsonInteger<std::uint64_t>(h.at("trials"), src, "trials");
    p.friction_angle_deg = h.at("friction_angle_deg").get<double>();
    p.seed = jsonInteger<std::uint64_t>(h.at("seed"), src, "seed");
    checksum = h.at("data_fnv1a64").get<std::string>();
    if (h.at("value_type").get<std::string>() != "float32") throwDataError(src, "header.value_type", "must be float32");
  } catch (const nlohmann::json::exception& e) {
    throwDataError(src, "header", std::string("missing or mistyped field: ") + e.what());
  }
  try {
    p.validate();
  } catch (const UsageError& e) {
    throwDataError(src, "header", e.what());
  }
  const size_t n = static_cast<size_t>(p.n_angle) * p.n_ratio;
  const size_t have = bytes.size() - 16 - head_len;
  if (have != n * 4)
    throwDataError(src, "data",
                   (have < n * 4 ? "truncated: " : "trailing bytes: ") + std::string("expected ") +
                       std::to_string(n * 4) + " value bytes, found " + std::to_string(have));
  const std::string data = bytes.substr(16 + head_len);
  if (hex64(fnv1a64(data)) != checksum) throwDataError(src, "data", "checksum mismatch (corrupt file)");
  std::vector<float> values(n);
  for (size_t i = 0; i < n; ++i) {
    const std::uint32_t u = getU32(data, 4 * i);
    std::memcpy(&values[i], &u, 4);
    if (!(values[i] >= 0.0f && values[i] <= 1.0f))
      throwDataError(src, "data", "value " + std::to_string(i) + " is not a probability");
  }
  return FcLut(p, std::move(values));
}

}  // namespace probgrasp::stats
