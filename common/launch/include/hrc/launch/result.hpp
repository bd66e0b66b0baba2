#pragma once
/// @file result.hpp
/// Result<T> for hrc::launch: a value or an error message (STYLE.md §4).
/// hrc::launch builds without hrc::comm, so it does not use hrc/comm/result.hpp;
/// the shape (has_value, value, error, operator bool) is the same.
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace hrc::launch {

/// An expected failure; the message names the file, the field path and the allowed values.
struct Error {
  std::string message;
  int exit_code{2};  ///< the process exit code this failure maps to (see exit_codes.hpp)
};

/// A value of type T or an Error.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}    // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}  // NOLINT
  bool has_value() const { return v_.index() == 0; }
  explicit operator bool() const { return has_value(); }
  T& value() & { check(); return std::get<0>(v_); }
  const T& value() const& { check(); return std::get<0>(v_); }
  T&& value() && { check(); return std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  /// The error; throws std::logic_error when the result holds a value.
  const Error& error() const {
    if (has_value()) throw std::logic_error("Result::error() called on a value");
    return std::get<1>(v_);
  }

 private:
  void check() const {
    if (!has_value()) throw std::logic_error("Result::value() on an error: " + std::get<1>(v_).message);
  }
  std::variant<T, Error> v_;
};

/// Success or an Error: `return Ok{};`.
using Ok = std::monostate;
using Status = Result<Ok>;

}  // namespace hrc::launch
