// The service's requests as the engine's queries (engine.h): defaults
// filled in (max_box 8, ratio 4, Draco 14 bits, speed 5) and the proto's
// unsigned fields bounded before they become ints. InvalidArgument for a
// value out of range or an unknown move rule; the rest is checked by the
// engine (ValidateRequest and its own checks).
//
//   ARISO_ASSIGN_OR_RETURN(ExtractQuery q, FromProto(request));
#pragma once

#include "absl/status/statusor.h"
#include "isosurface.pb.h"
#include "engine.h"

namespace ariso::server {

absl::StatusOr<ExtractQuery> FromProto(const v1::ExtractRequest& request);
// Prepare's isovalue is the band's lo when a band is given.
absl::StatusOr<IsosurfaceRequest> FromProto(const v1::PrepareRequest& request);

}  // namespace ariso::server
