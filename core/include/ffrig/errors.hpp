// Typed errors of the ffrig core. Every error names what is wrong and where
// (signal, sample, parameter); callers at process boundaries turn them into
// messages and keep running.
#pragma once

#include <stdexcept>
#include <string>

namespace ffrig {

/// Base of every error the core throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A configuration value is out of range or inconsistent (thrown at set-up time).
class ConfigError : public Error {
 public:
  using Error::Error;
};

/// A file, folder or stream cannot be read or written (missing, not a regular file, too large, a
/// write or rename that fails), or the bus cannot be opened. Not a config value's fault: the
/// message names the path or URL and what the system said.
class IoError : public Error {
 public:
  using Error::Error;
};

/// What another process wrote or sent breaks the rig's protocol: a task file, summary or message
/// that does not parse or holds values that do not fit together. The message names the file or
/// channel and what is wrong.
class ProtocolError : public Error {
 public:
  using Error::Error;
};

/// Signals that must have equal length do not.
class LengthMismatchError : public Error {
 public:
  using Error::Error;
};

/// A signal holds NaN or Inf; the message names the signal and the first bad sample.
class NonFiniteDataError : public Error {
 public:
  NonFiniteDataError(const std::string& signal, long sample, double value);
  const std::string& signal() const { return signal_; }
  long sample() const { return sample_; }

 private:
  std::string signal_;
  long sample_;
};

/// R_N is singular or so ill-conditioned that no estimate can be trusted
/// (e.g. the reference is zero, so nothing excites the basis functions).
class IllConditionedError : public Error {
 public:
  IllConditionedError(const std::string& what, double condition_number);
  double condition_number() const { return condition_number_; }

 private:
  double condition_number_;
};

/// A filter that must be stable is not (e.g. (Cfb + Cff(theta))^-1 for a theta
/// far from the true one); the message names the filter and its largest pole.
class UnstableFilterError : public Error {
 public:
  UnstableFilterError(const std::string& filter, double max_pole_magnitude);
  double max_pole_magnitude() const { return max_pole_magnitude_; }

 private:
  double max_pole_magnitude_;
};

}  // namespace ffrig
