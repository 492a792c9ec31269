// Recoverable errors as values, after abseil's Status: a canonical code and a message. The codes
// are the protocol's reply codes (common/protocol.h, PARASIM_STATUS_CODES, which says when to
// choose each); a session's model or timeline failure is kSessionFaulted, never kInternal, which
// is kept for broken invariants of the program itself.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "common/protocol.h"

namespace parasim {

#define PARASIM_ENUMERATOR(cpp, idl, meaning) cpp,
enum class StatusCode { PARASIM_STATUS_CODES(PARASIM_ENUMERATOR) };
#undef PARASIM_ENUMERATOR

// IdlName, Meaning and CountOf of a StatusCode, found by argument-dependent lookup.
PARASIM_DEFINE_NAMES(StatusCode, PARASIM_STATUS_CODES)

inline const char* StatusCodeName(StatusCode code) {
  const char* name = IdlName(code);
  return name ? name : "UNKNOWN";
}

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  std::string ToString() const {
    return ok() ? std::string("OK") : std::string(StatusCodeName(code_)) + ": " + message_;
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status OkStatus() { return Status(); }
inline Status InvalidArgumentError(std::string m) {
  return Status(StatusCode::kInvalidArgument, std::move(m));
}
inline Status NotFoundError(std::string m) { return Status(StatusCode::kNotFound, std::move(m)); }
inline Status FailedPreconditionError(std::string m) {
  return Status(StatusCode::kFailedPrecondition, std::move(m));
}
inline Status InternalError(std::string m) { return Status(StatusCode::kInternal, std::move(m)); }

/// A value or the Status saying why there is none.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(T value) : value_(std::move(value)) {}          // NOLINT(google-explicit-constructor)
  StatusOr(Status status) : status_(std::move(status)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  const T& value() const& { return *value_; }
  T& value() & { return *value_; }
  T&& value() && { return std::move(*value_); }
  const T& operator*() const& { return *value_; }
  const T* operator->() const { return &*value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace parasim
