// Text for ariso.v1 Extract answers, shared by ariso-client (its summary
// line and its JSON) and the server's log, so both name the same things.
//
//   MeshSummary(h)  "528 triangles", "6584 tetrahedra", or for a slice
//                   "slice at 5: 820 triangles (of 6584 tetrahedra)"
//   CacheSummary(h.cache())  "miss/miss/miss" (flags/partition/mesh), then
//                   ", tetrahedra hit" when that cache was consulted
#pragma once

#include <string>
#include <string_view>

#include "absl/strings/str_cat.h"
#include "header_proto.h"
#include "isosurface.pb.h"

namespace ariso {

inline std::string MeshSummary(const v1::ExtractHeader& h) {
  if (h.has_time()) {
    return absl::StrCat("slice at ", h.time(), ": ", h.triangles(), " triangles (of ", h.tetrahedra(), " tetrahedra)");
  }
  if (h.encoding() == v1::MESH_ENCODING_ARISO_TET) return absl::StrCat(h.tetrahedra(), " tetrahedra");
  return absl::StrCat(h.triangles(), " triangles");
}

inline std::string CacheSummary(const v1::CacheUse& proto) {
  const CacheReport c = FromProto(proto);
  std::string text = absl::StrCat(CacheUseName(c.flags), "/", CacheUseName(c.partition), "/", CacheUseName(c.mesh));
  if (c.tets != CacheUse::kNotUsed) absl::StrAppend(&text, ", tetrahedra ", CacheUseName(c.tets));
  return text;
}

}  // namespace ariso
