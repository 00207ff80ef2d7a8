#pragma once
// FNV-1a (64-bit) of a text as 16 hex digits: the scene's hash in run.h5 and summary.json,
// the scene file's in a sensitivity study. Not cryptographic: it tells files apart.
#include <cstdint>
#include <cstdio>
#include <string>

namespace nf {

inline std::string fnv1a_hex(const std::string& text) {
  uint64_t h = 14695981039346656037ull;  // the FNV offset basis
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace nf
