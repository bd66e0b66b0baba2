#pragma once
/// @file result.hpp
/// Minimal expected-like Result type for the collaboration core (no exceptions for expected errors).

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace hrc::collaboration {

/// Category of an expected failure.
enum class ErrorCode {
  InvalidArgument,  ///< a parameter is outside its allowed range
  OutOfRange,       ///< an index or time lies outside the clip
  Overlap,          ///< a new group overlaps an existing one
  EmptyClip,        ///< the operation needs a non-empty clip
  NotAllowed,       ///< the operation is not allowed in the current mode
  NotFound,         ///< a named item does not exist
  Parse,            ///< malformed input file or string
  Io,               ///< file or database failure
  Conflict,         ///< held by another (a task store scope another service acts in)
};

/// Returns a stable name for an error code ("invalid_argument", ...).
const char* to_string(ErrorCode code);

/// An expected failure: a code plus a human-readable message.
struct Error {
  ErrorCode code{ErrorCode::InvalidArgument};
  std::string message;
};

/// Value-or-error, like tl::expected<T, Error>.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}       // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}   // NOLINT(google-explicit-constructor)

  bool has_value() const { return v_.index() == 0; }
  explicit operator bool() const { return has_value(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const Error& error() const { return std::get<1>(v_); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Error> v_;
};

/// Success-or-error, like tl::expected<void, Error>.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)) {}  // NOLINT(google-explicit-constructor)
  bool has_value() const { return !error_.has_value(); }
  explicit operator bool() const { return has_value(); }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

using Status = Result<void>;

/// Shorthand for building an Error.
inline Error make_error(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

}  // namespace hrc::collaboration
