// Status propagation helpers. Abseil 20220623 (Debian 12) ships absl::Status
// and absl::StatusOr but not the RETURN_IF_ERROR / ASSIGN_OR_RETURN macros.
//
//   ARISO_RETURN_IF_ERROR(WriteHeader(out));
//   ARISO_ASSIGN_OR_RETURN(Grid<3> grid, ReadNrrd3(path));
#pragma once

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define ARISO_CONCAT_INNER(a, b) a##b
#define ARISO_CONCAT(a, b) ARISO_CONCAT_INNER(a, b)

#define ARISO_RETURN_IF_ERROR(expr)                \
  do {                                             \
    ::absl::Status ariso_status_ = (expr);         \
    if (!ariso_status_.ok()) return ariso_status_; \
  } while (false)

#define ARISO_ASSIGN_OR_RETURN(lhs, expr) \
  ARISO_ASSIGN_OR_RETURN_IMPL(ARISO_CONCAT(ariso_statusor_, __LINE__), lhs, expr)

#define ARISO_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                \
  if (!tmp.ok()) return std::move(tmp).status();    \
  lhs = std::move(tmp).value()
