# The ariso.v1 contract compiled to C++ messages and gRPC stubs. Kept in its
# own small target: the generated .grpc.pb.cc dominates build time.
add_library(ariso_proto STATIC ariso/v1/isosurface.proto)
target_link_libraries(ariso_proto PUBLIC protobuf::libprotobuf gRPC::grpc++ ariso_sanitize)
target_include_directories(ariso_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
protobuf_generate(TARGET ariso_proto LANGUAGE cpp APPEND_PATH
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET ariso_proto LANGUAGE grpc
                  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
                  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
                  APPEND_PATH PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})

# The conversions between the contract's messages and core's types, shared
# by the server and the clients.
add_library(ariso_proto_convert STATIC header_proto.cc request_proto.cc)
target_link_libraries(ariso_proto_convert PUBLIC ariso_proto ariso_product ariso_base PRIVATE ariso_warnings)
ariso_room(proto ariso_proto ariso_proto_convert)
