#pragma once
// The record structure of a ROS bag v2 file, checked before rosbag_storage reads it:
// rosbag trusts every declared length (record header, record data, a chunk's uncompressed
// size, an index's entry count) and allocates or reads by it, so a corrupt or hostile bag
// could make it allocate gigabytes or read past the records it describes.
#include <string>

namespace probgrasp::io::detail {

/// Largest chunk (uncompressed) or record a bag may declare: 1 GiB (rosbag writes 768 kB
/// chunks; one image message is a few MB).
constexpr double kBagRecordLimitBytes = 1024.0 * (1 << 20);

/// Walks the top-level records (and the records inside uncompressed chunks) and throws
/// DataError(path, "record at byte N", ...) when a declared length runs past the file or
/// its chunk, a chunk declares more than `memory_limit_bytes` uncompressed, or an index
/// declares more entries than its data holds. Reads only the record headers.
void checkBagRecords(const std::string& path, double memory_limit_bytes = kBagRecordLimitBytes);

}  // namespace probgrasp::io::detail
