// Request validation: bytes as an ExtractRequest and as a PrepareRequest
// (protobuf's parser), converted (FromProto) and checked against small 3D
// and 4D grids as the engine checks them before any work.
#include <variant>

#include "ariso/base/synthetic.h"
#include "ariso/product/product.h"
#include "request_proto.h"

namespace {

template <int D>
void Check(const ariso::Grid<D>& grid, const ariso::v1::ExtractRequest& extract,
           const ariso::v1::PrepareRequest& prepare) {
  if (auto q = ariso::FromProto(extract); q.ok()) (void)ariso::ValidateQuery(grid, *q);
  if (auto r = ariso::FromProto(prepare); r.ok()) (void)ariso::ValidateRequest(grid, *r);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const auto grid3 = std::get<ariso::Grid<3>>(ariso::MakeSynthetic("torus", {9, 9, 9}).value());
  static const auto grid4 = std::get<ariso::Grid<4>>(ariso::MakeSynthetic("moving-spheres", {5, 5, 5, 4}).value());
  ariso::v1::ExtractRequest extract;
  ariso::v1::PrepareRequest prepare;
  const bool e = extract.ParseFromArray(data, static_cast<int>(size));
  const bool p = prepare.ParseFromArray(data, static_cast<int>(size));
  if (!e && !p) return 0;
  Check(grid3, extract, prepare);
  Check(grid4, extract, prepare);
  return 0;
}
