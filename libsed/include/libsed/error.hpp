#pragma once
// Errors raised by libsed. Every user parameter is validated with a message that names the
// parameter, its value and the allowed range or choices (see check_* helpers below).
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sed {

/// A user parameter is out of range, non-finite, or names an unknown model.
/// The Python binding maps it to `pysed.ParameterError` (a ValueError).
class ParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A run went unstable (excessive overlap, non-finite state). The message says which grain,
/// what overlap and which time step would be stable.
class InstabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An input/output failure (file missing, wrong layout).
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
inline std::string format_value(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}
}  // namespace detail

/// Throws ParameterError unless value is finite and lo < value (or lo <= value) and value < hi (or <= hi).
inline void check_range(const std::string& name, double value, double lo, double hi,
                        bool lo_inclusive, bool hi_inclusive, const std::string& unit = "") {
  const bool ok = std::isfinite(value) && (lo_inclusive ? value >= lo : value > lo) &&
                  (hi_inclusive ? value <= hi : value < hi);
  if (ok) return;
  std::ostringstream m;
  m << name << " = " << detail::format_value(value) << " is invalid: must be ";
  if (!std::isfinite(value)) m << "a finite number ";
  else m << "";
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    m << "in " << (lo_inclusive ? "[" : "(") << detail::format_value(lo) << ", " << detail::format_value(hi)
      << (hi_inclusive ? "]" : ")");
  else if (has_lo)
    m << (lo_inclusive ? ">= " : "> ") << detail::format_value(lo);
  else if (has_hi)
    m << (hi_inclusive ? "<= " : "< ") << detail::format_value(hi);
  if (!unit.empty()) m << " (" << unit << ")";
  throw ParameterError(m.str());
}

inline void check_positive(const std::string& name, double value, const std::string& unit = "") {
  check_range(name, value, 0.0, INFINITY, false, false, unit);
}
inline void check_non_negative(const std::string& name, double value, const std::string& unit = "") {
  check_range(name, value, 0.0, INFINITY, true, false, unit);
}
inline void check_finite(const std::string& name, double value, const std::string& unit = "") {
  check_range(name, value, -INFINITY, INFINITY, false, false, unit);
}

/// Error for an unknown name in a registry, listing the valid names.
inline ParameterError unknown_name_error(const std::string& what, const std::string& name,
                                         const std::vector<std::string>& valid) {
  std::ostringstream m;
  m << what << " = '" << name << "' is unknown; valid choices: ";
  for (size_t i = 0; i < valid.size(); ++i) m << (i ? ", " : "") << "'" << valid[i] << "'";
  return ParameterError(m.str());
}

}  // namespace sed
