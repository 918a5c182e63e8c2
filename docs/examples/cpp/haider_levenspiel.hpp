#pragma once
// A new drag law, the worked example of docs/extending.md: Haider & Levenspiel (1989), Powder
// Technol. 58, 63-70, their Eq. 10 for spheres (sphericity 1),
//   C_d = 24/Re (1 + 0.1806 Re^0.6459) + 0.4251 / (1 + 6880.95 / Re),
// within a few per cent of the standard drag curve for Re up to 2.6e5.
// Installed as libsed/include/libsed/drag/haider_levenspiel.hpp; drag.hpp includes it and names
// HaiderLevenspiel in the registry (DragModel).
#include <cmath>

namespace sed::drag {

struct DragOptions;

/// Haider & Levenspiel (1989), spheres: C_d = 24/Re (1 + 0.1806 Re^0.6459) + 0.4251 / (1 + 6880.95/Re).
struct HaiderLevenspiel {
  static constexpr const char* name = "haider-levenspiel";  ///< what drag.law takes
  static HaiderLevenspiel from(const DragOptions&) { return {}; }  ///< no parameters of its own
  /// G(Re) = Re C_d(Re) [-]: 24 at Re -> 0 (Stokes), no division by a vanishing Re.
  double g(double re) const { return 24.0 * (1.0 + 0.1806 * std::pow(re, 0.6459)) + 0.4251 * re * re / (re + 6880.95); }
};

}  // namespace sed::drag
