#include "ariso/meshes/mesh_reader.h"

namespace ariso::mesh_io_internal {

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

bool AddFan(const std::vector<uint32_t>& corners, std::vector<Simplex<3>>& out) {
  if (corners.size() < 3) return false;
  for (size_t k = 1; k + 1 < corners.size(); ++k) out.push_back({corners[0], corners[k], corners[k + 1]});
  return true;
}

}  // namespace ariso::mesh_io_internal
