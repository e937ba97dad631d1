#pragma once
// RFC 4648 base64 (with '=' padding), through Boost's base64_from_binary: how the report
// carries binary buffers inside JavaScript files (file:// pages cannot fetch()).
#include <cstddef>
#include <string>

namespace probgrasp::report {

std::string base64(const void* data, size_t bytes);

}  // namespace probgrasp::report
