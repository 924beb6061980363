// The bearer-token check and the choice of credentials, without a server.
#include "auth.h"

#include <gtest/gtest.h>

namespace ariso::server {
namespace {

grpc::Status Check(const std::string& path, const char* authorization) {
  grpc::AuthMetadataProcessor::InputMetadata metadata;
  metadata.emplace(":path", path);
  if (authorization != nullptr) metadata.emplace("authorization", authorization);
  grpc::AuthMetadataProcessor::OutputMetadata consumed, response;
  return BearerTokenCheck("s3cret").Process(metadata, nullptr, &consumed, &response);
}

TEST(BearerTokenCheck, PassesOnlyTheExactToken) {
  const std::string extract = "/ariso.v1.IsosurfaceService/Extract";
  EXPECT_TRUE(Check(extract, "Bearer s3cret").ok());
  for (const char* wrong : {"Bearer s3cre", "Bearer s3cret2", "bearer s3cret", "s3cret", "", "Bearer  s3cret"}) {
    const grpc::Status s = Check(extract, wrong);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAUTHENTICATED) << wrong;
    EXPECT_EQ(s.error_message(), "wrong bearer token") << wrong;
  }
  const grpc::Status none = Check(extract, nullptr);
  EXPECT_EQ(none.error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_NE(none.error_message().find("authorization: Bearer"), std::string::npos);
}

TEST(BearerTokenCheck, HealthAndReflectionStayOpen) {
  EXPECT_TRUE(Check("/grpc.health.v1.Health/Check", nullptr).ok());
  EXPECT_TRUE(Check("/grpc.health.v1.Health/Watch", nullptr).ok());
  EXPECT_TRUE(Check("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", nullptr).ok());
  for (const std::string path : {"/ariso.v1.IsosurfaceService/ListVolumes", "/ariso.v1.IsosurfaceService/GetStats",
                                 "/grpc.healthy/Check", "/x/grpc.health.v1.Health/Check"}) {
    EXPECT_FALSE(Check(path, nullptr).ok()) << path;
  }
}

TEST(ServerCredentialsFor, RefusesATokenInPlaintextOffLoopback) {
  for (const std::string local : {"127.0.0.1:50051", "127.1.2.3:0", "[::1]:50051", "localhost:50051",
                                  "unix:/tmp/ariso.sock", "unix-abstract:ariso"}) {
    EXPECT_TRUE(IsLocalAddress(local)) << local;
    EXPECT_TRUE(ServerCredentialsFor(local, std::nullopt, "t").ok()) << local;
  }
  for (const std::string open : {"0.0.0.0:50051", "[::]:50051", "10.0.0.7:50051", "ariso.example:443"}) {
    EXPECT_FALSE(IsLocalAddress(open)) << open;
    const auto refused = ServerCredentialsFor(open, std::nullopt, "t");
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument) << open;
    EXPECT_TRUE(ServerCredentialsFor(open, std::nullopt, "").ok()) << open;                          // no token
    EXPECT_TRUE(ServerCredentialsFor(open, grpc::SslServerCredentialsOptions(), "t").ok()) << open;  // TLS
  }
}

}  // namespace
}  // namespace ariso::server
