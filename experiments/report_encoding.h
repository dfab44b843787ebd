// Base64 (RFC 4648) for the arrays a report page embeds: float32 and uint32 arrays are sent as
// their little-endian bytes and read in the page as typed arrays.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sdslam {

std::string Base64(const void* data, size_t bytes);
std::string Base64Floats(const std::vector<float>& v);
std::string Base64Uints(const std::vector<uint32_t>& v);

}  // namespace sdslam
