#pragma once
// PLY headers declare element counts (`element vertex N`); assimp reserves and loops by
// them before it notices the data is missing, so a 200-byte file declaring 4e9 vertices
// would allocate gigabytes or run for minutes. Checked here first.
#include <string>

namespace probgrasp::geometry::detail {

/// For a file starting with "ply": throws DataError(path, "element NAME", ...) when the
/// elements the header declares need more bytes than follow the header (binary: the sum of
/// the property sizes, a list at least its count; ASCII: at least two characters per
/// property value, a number and a separator), or when the header has no end_header line
/// (assimp would loop forever). Other files: no effect.
void refusePlyCountsBeyondFile(const std::string& path);

}  // namespace probgrasp::geometry::detail
