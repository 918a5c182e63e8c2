#include "libsed/distribution.hpp"

#include <algorithm>
#include <cmath>

#include "libsed/error.hpp"
#include "libsed/units.hpp"

namespace sed {

std::vector<std::string> grain_size_distribution_names() { return {"monodisperse", "uniform", "lognormal"}; }

void GrainSizeOptions::validate() const {
  const auto names = grain_size_distribution_names();
  if (std::find(names.begin(), names.end(), distribution) == names.end())
    throw unknown_name_error("grain_size.distribution", distribution, names);
  check_range("grain_size.uniform_half_width", uniform_half_width, 0.0, 1.0, true, false, "fraction of d");
  check_range("grain_size.lognormal_sigma", lognormal_sigma, 0.0, 1.0, false, true, "std of ln d");
  check_positive("grain_size.lognormal_min", lognormal_min, "d");
  check_range("grain_size.lognormal_max", lognormal_max, lognormal_min, INFINITY, false, false, "d");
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
    double d;
    do {
      d = std::exp(mu + lognormal_sigma * rng.normal());
    } while (d < lognormal_min || d > lognormal_max);
    return d;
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
