#pragma once
// Early-return helpers for Status-returning backend code. Internal to
// storage/; not part of the ModelStore interface.

#include <utility>

#include "storage/status.h"

#define SIGHTLINE_RETURN_IF_ERROR(expr)                                 \
  do {                                                                  \
    if (::sightline::storage::Status status_ = (expr); !status_.ok()) { \
      return status_;                                                   \
    }                                                                   \
  } while (false)

// `lhs` = the value of the StatusOr `expr`, or return its status.
#define SIGHTLINE_ASSIGN_OR_RETURN(lhs, expr) \
  SIGHTLINE_ASSIGN_OR_RETURN_IMPL(SIGHTLINE_STATUS_CONCAT(status_or_, __LINE__), lhs, expr)

#define SIGHTLINE_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                    \
  if (!tmp.ok()) return tmp.status();                   \
  lhs = std::move(*tmp)

#define SIGHTLINE_STATUS_CONCAT(a, b) SIGHTLINE_STATUS_CONCAT_INNER(a, b)
#define SIGHTLINE_STATUS_CONCAT_INNER(a, b) a##b
