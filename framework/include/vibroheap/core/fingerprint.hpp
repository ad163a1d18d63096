#pragma once
// A stable fingerprint of a text: 64-bit FNV-1a as 16 hex digits. The same text gives the same
// fingerprint in every build and on every machine (std::hash promises neither), so fingerprints
// can be written into files and compared later: a sweep point's resolved parameters, the short
// hash in a point's name.
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace vibroheap {

inline std::string fingerprint(std::string_view text) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace vibroheap
