// The service's requests and the queries they carry (extract_query.h), for
// the server and ariso-client alike. FromProto fills in the defaults
// (max_box 8, ratio 4, Draco 14 bits, speed 8) and bounds the proto's
// unsigned fields before they become ints: InvalidArgument for a value out
// of range or an unknown move rule; the rest is checked by the engine
// (ValidateRequest and its own checks). ToProto writes every field of the
// query (`progress`, the call's own option, is the caller's).
//
//   ARISO_ASSIGN_OR_RETURN(ExtractQuery q, FromProto(request));
//   v1::ExtractRequest r = ToProto(q);
#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "ariso/product/extract_query.h"
#include "isosurface.pb.h"

namespace ariso {

absl::StatusOr<ExtractQuery> FromProto(const v1::ExtractRequest& request);
v1::ExtractRequest ToProto(const ExtractQuery& query);
// Prepare's isovalue is the band's lo when a band is given.
absl::StatusOr<IsosurfaceRequest> FromProto(const v1::PrepareRequest& request);
// The partition fields of `request` (its band, ROI, options and isovalue).
v1::PrepareRequest PrepareRequestOf(const std::string& volume_id, const IsosurfaceRequest& request);

}  // namespace ariso
