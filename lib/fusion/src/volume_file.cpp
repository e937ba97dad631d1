#include "probgrasp/fusion/volume_file.hpp"

#include <cmath>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "probgrasp/core/atomic_file.hpp"
#include "probgrasp/core/error.hpp"
#include "probgrasp/core/json_integer.hpp"

namespace probgrasp::fusion {
namespace {
constexpr char kMagic[8] = {'P', 'G', 'V', 'O', 'L', 'U', 'M', 'E'};
constexpr char kEnd[8] = {'P', 'G', 'V', 'O', 'L', 'E', 'N', 'D'};

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void add(const void* p, size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
};

const char* kChannelNames[] = {"mu_normalized", "weight", "tau_sq_normalized", "v_normalized"};
}  // namespace

void saveVolume(const TsdfVolume& vol, const std::filesystem::path& path) {
  nlohmann::json h;
  const Eigen::AlignedBox3d box = vol.box();
  h["box_m"] = {box.min().x(), box.min().y(), box.min().z(), box.max().x(), box.max().y(), box.max().z()};
  h["voxel_size_m"] = vol.voxelSize();
  h["truncation_m"] = vol.truncation();
  h["block_side"] = kBlockSide;
  h["block_dims"] = {vol.blockDims().x(), vol.blockDims().y(), vol.blockDims().z()};
  h["channels"] = vol.channels();
  h["channel_names"] = std::vector<std::string>(kChannelNames, kChannelNames + vol.channels());
  h["initial"] = vol.initialValues();
  h["dense"] = vol.dense();
  h["blocks"] = vol.blockCount();
  h["metadata"] = vol.metadata;
  const std::string header = h.dump();
  writeFileAtomically(path, [&](std::ostream& os) {
    Fnv fnv;
    auto put = [&](const void* p, size_t n) {
      fnv.add(p, n);
      os.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
    };
    put(kMagic, 8);
    const std::uint32_t version = kVolumeFileVersion, n = static_cast<std::uint32_t>(header.size());
    put(&version, 4);
    put(&n, 4);
    put(header.data(), header.size());
    const size_t block_bytes = vol.bytesPerBlock();
    for (int32_t id : vol.sortedBlockIds()) {
      const Eigen::Vector3i& bc = vol.blockCoord(id);
      const std::int32_t c[3] = {bc.x(), bc.y(), bc.z()};
      put(c, 12);
      put(vol.channel(id, 0), block_bytes);
    }
    const std::uint64_t sum = fnv.h;
    os.write(reinterpret_cast<const char*>(&sum), 8);
    os.write(kEnd, 8);
  });
}

std::unique_ptr<TsdfVolume> loadVolume(const std::filesystem::path& path, double memory_limit_bytes) {
  const std::string src = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throwDataError(src, "", "cannot open the volume file");
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(0);
  Fnv fnv;
  auto get = [&](void* p, size_t n, const char* field) {
    in.read(static_cast<char*>(p), static_cast<std::streamsize>(n));
    if (!in) throwDataError(src, field, "truncated file (" + std::to_string(file_size) + " bytes)");
    fnv.add(p, n);
  };
  char magic[8];
  if (file_size < 16) throwDataError(src, "magic", "not a probgrasp volume file (too short)");
  get(magic, 8, "magic");
  if (std::memcmp(magic, kMagic, 8) != 0) throwDataError(src, "magic", "not a probgrasp volume file");
  std::uint32_t version = 0, n = 0;
  get(&version, 4, "version");
  if (version != kVolumeFileVersion)
    throwDataError(src, "version",
                   "unsupported volume file version " + std::to_string(version) + " (this build reads " +
                       std::to_string(kVolumeFileVersion) + ")");
  get(&n, 4, "header");
  if (n > file_size) throwDataError(src, "header", "truncated file (header length " + std::to_string(n) + ")");
  std::string header(n, '\0');
  get(header.data(), n, "header");
  nlohmann::json h;
  try {
    h = nlohmann::json::parse(header);
  } catch (const std::exception& e) {
    throwDataError(src, "header", std::string("corrupt JSON header: ") + e.what());
  }
  std::unique_ptr<TsdfVolume> vol;
  size_t blocks = 0;
  try {
    const auto b = h.at("box_m").get<std::vector<double>>();
    if (b.size() != 6) throwDataError(src, "box_m", "expected 6 numbers");
    // Read as doubles: nlohmann's get<float> of 1e300 is an out-of-range cast (undefined).
    const auto initial_d = h.at("initial").get<std::vector<double>>();
    std::vector<float> initial;
    for (const double v : initial_d) {
      if (!std::isfinite(v) || std::abs(v) > 3.0e38) throwDataError(src, "initial", "values must be finite floats");
      initial.push_back(static_cast<float>(v));
    }
    const int channels = jsonInteger<int>(h.at("channels"), src, "channels", 2, 4);
    if (channels != static_cast<int>(initial.size()) || channels < 2 || channels > 4)
      throwDataError(src, "channels", "inconsistent channel count");
    if (jsonInteger<int>(h.at("block_side"), src, "block_side") != kBlockSide)
      throwDataError(src, "block_side", "unsupported block side");
    blocks = jsonInteger<size_t>(h.at("blocks"), src, "blocks");
    const Eigen::AlignedBox3d box(Eigen::Vector3d(b[0], b[1], b[2]), Eigen::Vector3d(b[3], b[4], b[5]));
    const double vs = h.at("voxel_size_m").get<double>();
    const double trunc = h.at("truncation_m").get<double>();
    // The file is at fault here, not a flag: named as such (exit 1) before TsdfVolume's own
    // parameter checks (exit 2) could blame --voxel-size or --bounds.
    if (!(vs > 0) || !std::isfinite(vs)) throwDataError(src, "voxel_size_m", "must be a finite number > 0");
    if (!(trunc > 0) || !std::isfinite(trunc)) throwDataError(src, "truncation_m", "must be a finite number > 0");
    if (!box.min().allFinite() || !box.max().allFinite() || (box.max().array() <= box.min().array()).any())
      throwDataError(src, "box_m", "the box is empty or inverted (each max must exceed its min)");
    try {
      vol = std::make_unique<TsdfVolume>(box, vs, trunc, initial, memory_limit_bytes, false);
    } catch (const Error& e) {  // a bad box / size (UsageError) or over the memory limit (DataError)
      throwDataError(src, "header", e.what());
    }
    const nlohmann::json& jd = h.at("block_dims");
    if (!jd.is_array() || jd.size() != 3) throwDataError(src, "block_dims", "expected 3 integers");
    const Eigen::Vector3i dims(jsonInteger<int>(jd[0], src, "block_dims[0]"),
                               jsonInteger<int>(jd[1], src, "block_dims[1]"),
                               jsonInteger<int>(jd[2], src, "block_dims[2]"));
    if (dims != vol->blockDims()) throwDataError(src, "block_dims", "do not match the box and voxel size");
    vol->metadata = h.value("metadata", nlohmann::json::object());
  } catch (const nlohmann::json::exception& e) {
    throwDataError(src, "header", std::string("missing or invalid field: ") + e.what());
  }
  const size_t block_bytes = vol->bytesPerBlock();
  // Compared by division first: a declared block count near 2^64 would wrap the product.
  const std::uint64_t room = file_size >= 32ull + n ? file_size - 32ull - n : 0;
  if (blocks > room / (12ull + block_bytes))
    throwDataError(src, "blocks",
                   "truncated file: the header declares " + std::to_string(blocks) + " blocks of " +
                       std::to_string(12 + block_bytes) + " bytes, more than the file of " + std::to_string(file_size) +
                       " bytes holds");
  const std::uint64_t expected = 16ull + n + blocks * (12ull + block_bytes) + 16ull;
  if (file_size < expected)
    throwDataError(
        src, "blocks",
        "truncated file: " + std::to_string(file_size) + " bytes, the header promises " + std::to_string(expected));
  if (file_size > expected) throwDataError(src, "blocks", "trailing bytes after the volume end marker");
  const Eigen::Vector3i bd = vol->blockDims();
  for (size_t i = 0; i < blocks; ++i) {
    std::int32_t c[3];
    get(c, 12, "blocks");
    const Eigen::Vector3i bc(c[0], c[1], c[2]);
    if ((bc.array() < 0).any() || (bc.array() >= bd.array()).any())
      throwDataError(src, "block " + std::to_string(i), "coordinates outside the volume");
    const int64_t lin = vol->linearBlock(bc);
    if (vol->blockIdLinear(lin) >= 0) throwDataError(src, "block " + std::to_string(i), "duplicate block");
    const int32_t id = vol->allocate(lin);
    get(vol->channel(id, 0), block_bytes, "blocks");
  }
  const std::uint64_t want = fnv.h;
  std::uint64_t sum = 0;
  char end[8];
  in.read(reinterpret_cast<char*>(&sum), 8);
  in.read(end, 8);
  if (!in) throwDataError(src, "checksum", "truncated file");
  if (std::memcmp(end, kEnd, 8) != 0) throwDataError(src, "end", "missing end marker");
  if (sum != want) throwDataError(src, "checksum", "checksum mismatch: the file is corrupt");
  return vol;
}

}  // namespace probgrasp::fusion
