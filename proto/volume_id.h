// The ariso.v1 rule for volume ids, shared by the server (catalog, request
// checks) and the clients (which send the id as `x-ariso-volume` metadata,
// where only such plain text is allowed): 1-64 characters of A-Z a-z 0-9 _ . -
#pragma once

#include <string_view>

namespace ariso {

inline bool IsValidVolumeId(std::string_view id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace ariso
