#pragma once
/// Typed exceptions of mccd. Bad input and misuse throw; search outcomes are statuses.
/// In Python: Error -> mccd.MccdError, InvalidInputError -> mccd.InvalidInputError (also
/// ValueError), NumericalError / NotAvailableError -> also RuntimeError.
#include <stdexcept>
#include <string>

namespace mccd {

/// Base of every exception mccd throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The caller passed something that violates a documented rule (the message names it).
class InvalidInputError : public Error {
 public:
  using Error::Error;
};

/// A computation could not be completed to the required accuracy.
class NumericalError : public Error {
 public:
  using Error::Error;
};

/// A feature was requested that this build does not have (e.g. OMPL).
class NotAvailableError : public Error {
 public:
  using Error::Error;
};

/// Formats a number for error messages: shortest round-trip-ish representation.
std::string fmt(double value);

/// Throws InvalidInputError(message) when `condition` is false. Never compiled out.
inline void require(bool condition, const std::string& message) {
  if (!condition) throw InvalidInputError(message);
}

}  // namespace mccd
