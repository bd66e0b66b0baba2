#pragma once
/// @file result.hpp
/// Expected-failure reporting for the hrc API: Result<T> holds a value or an Error, Status is Result<void>.
/// Bugs and broken invariants throw hrc::LogicError instead (see ../shared/STYLE.md §4).
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace hrc {

/// Category of an expected failure.
enum class ErrorCode { InvalidArgument, NotFound, Timeout, Unavailable, VendorError, BadData, Unsupported };

/// Name of an error code, for messages.
const char* to_string(ErrorCode code);

/// An expected failure: a code and a message that names what, where and the allowed range.
struct Error {
  ErrorCode code{ErrorCode::InvalidArgument};
  std::string message;
};

/// Thrown for programming errors (misuse of the API, broken invariants), never for expected failures.
class LogicError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// A value of type T or an Error.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}  // NOLINT
  bool has_value() const { return v_.index() == 0; }
  explicit operator bool() const { return has_value(); }
  T& value() & { check(); return std::get<0>(v_); }
  const T& value() const& { check(); return std::get<0>(v_); }
  T&& value() && { check(); return std::get<0>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  const Error& error() const {
    if (has_value()) throw LogicError("Result::error() called on a value");
    return std::get<1>(v_);
  }

 private:
  void check() const {
    if (!has_value()) throw LogicError("Result::value() called on an error: " + std::get<1>(v_).message);
  }
  std::variant<T, Error> v_;
};

/// Success or an Error.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)) {}  // NOLINT
  bool has_value() const { return !error_; }
  explicit operator bool() const { return has_value(); }
  const Error& error() const {
    if (!error_) throw LogicError("Status::error() called on success");
    return *error_;
  }

 private:
  std::optional<Error> error_;
};

using Status = Result<void>;

/// Shorthand for building an Error result.
inline Error make_error(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

}  // namespace hrc
