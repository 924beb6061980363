# ariso-client: the thin command-line client of the ariso.v1 service.
add_executable(ariso-client ariso_client.cc)
target_link_libraries(ariso-client PRIVATE ariso_proto ariso_cli_common gRPC::grpc++ ariso_warnings)
