// What a client asks of a served volume (ariso.v1 ExtractRequest without the
// call's own options): the isosurface request, the product's encoding and
// extras. The engine answers it (server/engine.h); proto/request_proto.h
// converts it to and from the contract.
//
//   ExtractQuery q;
//   q.volume_id = "head";
//   q.request.isovalue = 1150.5;
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "ariso/extract/isosurface.h"
#include "ariso/meshes/draco_codec.h"

namespace ariso {

struct ExtractQuery {
  std::string volume_id;
  IsosurfaceRequest request;
  DracoOptions draco;
  bool analyze = false;                    // topology in the stats
  std::optional<double> time;              // 4D or interval slice (world time, or layer coordinate)
  std::vector<double> interval_isovalues;  // 3D interval volume
  bool boundary = false;                   // interval volume, no time: its boundary surface (triangles)
  bool glb = false;                        // triangles as one glTF binary (gltf.h) instead of Draco streams
};

}  // namespace ariso
