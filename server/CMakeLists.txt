# The service's library (catalog, caches, engine, gRPC handlers) and the
# ariso-server executable.
add_library(ariso_service STATIC admission.cc auth.cc catalog.cc stage_cache.cc cache_keys.cc engine.cc service.cc)
target_include_directories(ariso_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The service sits on the product path: it includes product, the file layers
# and base, never the algorithm layers below product.
target_link_libraries(ariso_service
  PUBLIC ariso_product ariso_meshes ariso_volumes ariso_base ariso_proto ariso_proto_convert gRPC::grpc++
  PRIVATE tomlplusplus::tomlplusplus ariso_warnings)

add_executable(ariso-server main.cc signals.cc)
target_link_libraries(ariso-server PRIVATE ariso_service ariso_cli_common gRPC::grpc++_reflection ariso_warnings)
ariso_room(server ariso_service ariso-server)
