#include "libsed/distribution.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "libsed/error.hpp"
#include "libsed/units.hpp"

namespace sed {

std::vector<std::string> grain_size_distribution_names() { return {"monodisperse", "uniform", "lognormal"}; }

namespace {
// the least probability of [lognormal_min, lognormal_max]: at most ~1000 draws a grain on average
// (a paper-size bed of 15000 grains at 1e-6 would take 1.5e10 draws, hours)
constexpr double min_lognormal_mass = 1e-3;
constexpr double max_lognormal_tries = 1e8;   // draws per diameter before giving up: exp(-100) at that mass

// Probability that ln d ~ N(-sigma^2/2, sigma) falls in [ln lo, ln hi], from the tail on the side
// of the interval so that a far tail is not lost to rounding (1 - Phi near 1).
double lognormal_mass(double sigma, double lo, double hi) {
  const double mu = -0.5 * sigma * sigma;
  const double a = (std::log(lo) - mu) / (sigma * std::sqrt(2.0)), b = (std::log(hi) - mu) / (sigma * std::sqrt(2.0));
  if (a >= 0.0) return 0.5 * (std::erfc(a) - std::erfc(b));
  if (b <= 0.0) return 0.5 * (std::erfc(-b) - std::erfc(-a));
  return 1.0 - 0.5 * (std::erfc(b) + std::erfc(-a));
}
}  // namespace

void GrainSizeOptions::validate() const {
  const auto names = grain_size_distribution_names();
  if (std::find(names.begin(), names.end(), distribution) == names.end())
    throw unknown_name_error("grain_size.distribution", distribution, names);
  check_range("grain_size.uniform_half_width", uniform_half_width, 0.0, 1.0, true, false, "fraction of d");
  check_range("grain_size.lognormal_sigma", lognormal_sigma, 0.0, 1.0, false, true, "std of ln d");
  check_positive("grain_size.lognormal_min", lognormal_min, "d");
  check_range("grain_size.lognormal_max", lognormal_max, lognormal_min, INFINITY, false, false, "d");
  if (distribution != "lognormal") return;
  const double mass = lognormal_mass(lognormal_sigma, lognormal_min, lognormal_max);
  if (!(mass >= min_lognormal_mass)) {
    std::ostringstream m;
    m << "grain_size.lognormal_min = " << detail::format_value(lognormal_min)
      << ", grain_size.lognormal_max = " << detail::format_value(lognormal_max)
      << " (d) with grain_size.lognormal_sigma = " << detail::format_value(lognormal_sigma)
      << " keep a probability of only " << mass << " of the lognormal distribution: must be at least "
      << min_lognormal_mass << " (diameters are drawn until one falls in [lognormal_min, lognormal_max]); "
      << "widen the bounds around the mean diameter 1 or raise lognormal_sigma";
    throw ParameterError(m.str());
  }
}

double GrainSizeOptions::max_diameter() const {
  if (distribution == "uniform") return 1.0 + uniform_half_width;
  if (distribution == "lognormal") return lognormal_max;
  return 1.0;
}
double GrainSizeOptions::min_diameter() const {
  if (distribution == "uniform") return 1.0 - uniform_half_width;
  if (distribution == "lognormal") return lognormal_min;
  return 1.0;
}

double GrainSizeOptions::draw(Rng& rng) const {
  if (distribution == "uniform") return rng.uniform(1.0 - uniform_half_width, 1.0 + uniform_half_width);
  if (distribution == "lognormal") {
    // ln d ~ N(mu, sigma) with mu = -sigma^2/2 so that <d> = 1 (before truncation).
    const double mu = -0.5 * lognormal_sigma * lognormal_sigma;
    for (double tries = 0; tries < max_lognormal_tries; ++tries) {
      const double d = std::exp(mu + lognormal_sigma * rng.normal());
      if (d >= lognormal_min && d <= lognormal_max) return d;
    }
    std::ostringstream m;
    m << "grain_size: no lognormal diameter (lognormal_sigma = " << detail::format_value(lognormal_sigma)
      << ") fell in [lognormal_min, lognormal_max] = [" << detail::format_value(lognormal_min) << ", "
      << detail::format_value(lognormal_max) << "] d in " << max_lognormal_tries
      << " draws; the bounds keep a probability of " << lognormal_mass(lognormal_sigma, lognormal_min, lognormal_max)
      << " (validate() refuses below " << min_lognormal_mass << ")";
    throw ParameterError(m.str());
  }
  return 1.0;
}

std::vector<double> GrainSizeOptions::draw(Rng& rng, std::size_t n) const {
  std::vector<double> d(n);
  for (auto& v : d) v = draw(rng);
  return d;
}

double GrainSizeOptions::mean_volume() const {
  double mean_d3 = 1.0;
  if (distribution == "uniform") {
    const double a = 1.0 - uniform_half_width, b = 1.0 + uniform_half_width;
    mean_d3 = b > a ? (std::pow(b, 4) - std::pow(a, 4)) / (4.0 * (b - a)) : 1.0;
  } else if (distribution == "lognormal") {
    const double s2 = lognormal_sigma * lognormal_sigma;
    mean_d3 = std::exp(3.0 * (-0.5 * s2) + 4.5 * s2);  // E[d^3] of the untruncated law
  }
  return pi / 6.0 * mean_d3;
}

}  // namespace sed
