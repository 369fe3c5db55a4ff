#pragma once
// gtest helpers for Status values and protobuf messages, so a failure prints
// the code, the message and the differing fields.

#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "google/protobuf/message.h"
#include "google/protobuf/util/message_differencer.h"
#include "storage/status.h"

namespace sightline::storage {

inline const char* CodeName(Code code) {
  switch (code) {
    case Code::kOk:
      return "OK";
    case Code::kNotFound:
      return "NOT_FOUND";
    case Code::kAlreadyExists:
      return "ALREADY_EXISTS";
    case Code::kInvalidArgument:
      return "INVALID_ARGUMENT";
    case Code::kFailedPrecondition:
      return "FAILED_PRECONDITION";
    case Code::kAborted:
      return "ABORTED";
    case Code::kUnavailable:
      return "UNAVAILABLE";
    case Code::kDataLoss:
      return "DATA_LOSS";
    case Code::kInternal:
      return "INTERNAL";
  }
  return "?";
}

// Found by gtest through argument-dependent lookup.
inline void PrintTo(Code code, std::ostream* os) { *os << CodeName(code); }

namespace testing {

inline ::testing::AssertionResult HasCode(const Status& status, Code code) {
  if (status.code() == code) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "expected " << CodeName(code) << ", got "
                                       << CodeName(status.code()) << ": " << status.message();
}
template <typename T>
::testing::AssertionResult HasCode(const StatusOr<T>& result, Code code) {
  return HasCode(result.status(), code);
}

inline ::testing::AssertionResult IsOk(const Status& status) { return HasCode(status, Code::kOk); }
template <typename T>
::testing::AssertionResult IsOk(const StatusOr<T>& result) {
  return IsOk(result.status());
}

inline ::testing::AssertionResult ProtoEqual(const google::protobuf::Message& expected,
                                             const google::protobuf::Message& actual) {
  google::protobuf::util::MessageDifferencer differencer;
  std::string differences;
  differencer.ReportDifferencesToString(&differences);
  if (differencer.Compare(expected, actual)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << differences;
}

}  // namespace testing
}  // namespace sightline::storage
