# The client side of ariso.v1: the connection library (also used by the
# service tests), ariso-client (thin CLI) and ariso-bench (load generator).
add_library(ariso_client_lib STATIC connection.cc)
target_include_directories(ariso_client_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The clients, like the service, include product, the file layers and base.
target_link_libraries(ariso_client_lib PUBLIC ariso_proto ariso_product ariso_meshes ariso_volumes ariso_base
                                              gRPC::grpc++ PRIVATE ariso_warnings)

add_executable(ariso-client ariso_client.cc)
target_link_libraries(ariso-client PRIVATE ariso_client_lib ariso_proto_convert ariso_cli_common ariso_warnings)

add_library(ariso_load STATIC load.cc)
target_link_libraries(ariso_load PUBLIC ariso_client_lib ariso_proto_convert PRIVATE absl::str_format ariso_warnings)

add_executable(ariso-bench ariso_bench.cc)
target_link_libraries(ariso-bench PRIVATE ariso_load ariso_cli_common ariso_warnings)
ariso_room(client ariso_client_lib ariso-client ariso_load ariso-bench)
