#pragma once
// Building blocks of contact laws, composed by contact::Law (law.hpp). All in reduced units.
// Notation: overlap delta >= 0 [d], effective radius R* = r_i r_j / (r_i + r_j) [d] (r_i for a
// wall), effective mass m* = m_i m_j / (m_i + m_j) [m] (m_i against a fixed grain or a wall).
#include <cmath>

#include "libsed/units.hpp"

namespace sed::contact {

// ---------------------------------------------------------------- normal elastic parts

/// Linear spring F = k_n delta (the paper's model; Duran et al. 2012).
struct LinearSpring {
  double k = 5000.0;  ///< k_n [m g / d]
  double force(double delta, double /*r_eff*/) const { return k * delta; }
  /// Contact stiffness dF/d(delta) [m g/d].
  double stiffness(double /*delta*/, double /*r_eff*/) const { return k; }
  double energy(double delta, double /*r_eff*/) const { return 0.5 * k * delta * delta; }
  /// Largest stiffness reached in a binary impact at speed v (for time-step bounds).
  double peak_stiffness(double /*m_eff*/, double /*r_eff*/, double /*v*/) const { return k; }
};

/// Hertz spring F = (4/3) E* sqrt(R*) delta^{3/2} (Johnson 1985), E* = E / (2 (1 - nu^2)) for two
/// grains of one material, E for a grain on a rigid wall (treated like a grain, E* as for pairs).
struct HertzSpring {
  double e_eff = 1.0;  ///< E* [m g / d^2]
  double force(double delta, double r_eff) const {
    return 4.0 / 3.0 * e_eff * std::sqrt(r_eff * delta) * delta;
  }
  double stiffness(double delta, double r_eff) const { return 2.0 * e_eff * std::sqrt(r_eff * delta); }
  double energy(double delta, double r_eff) const {
    return 8.0 / 15.0 * e_eff * std::sqrt(r_eff) * delta * delta * std::sqrt(delta);
  }
  /// Maximum overlap of an undamped Hertz impact: (15 m* v^2 / (16 E* sqrt(R*)))^{2/5}.
  double max_overlap(double m_eff, double r_eff, double v) const {
    return std::pow(15.0 * m_eff * v * v / (16.0 * e_eff * std::sqrt(r_eff)), 0.4);
  }
  double peak_stiffness(double m_eff, double r_eff, double v) const {
    return stiffness(max_overlap(m_eff, r_eff, v), r_eff);
  }
};

// ---------------------------------------------------------------- normal damping parts

/// Dashpot with a fixed coefficient gamma_n: F = gamma_n d(delta)/dt (paper default 4.7 m sqrt(g/d)).
struct ConstantDamping {
  double gamma = 4.7;  ///< gamma_n [m sqrt(g/d)]
  double coefficient(double /*stiffness*/, double /*m_eff*/) const { return gamma; }
};

/// Dashpot set from a restitution coefficient e: gamma_n = factor sqrt(k m*), with
/// factor = 2 beta for the linear spring (exact: e is then independent of the pair and of the
/// impact speed) and 2 sqrt(5/6) beta for Hertz (Tsuji et al. 1992, approximately e),
/// beta = -ln(e) / sqrt(pi^2 + ln(e)^2).
struct RestitutionDamping {
  double factor = 0.0;
  static double beta(double restitution) {
    const double l = std::log(restitution);
    return -l / std::sqrt(pi * pi + l * l);
  }
  double coefficient(double stiffness, double m_eff) const { return factor * std::sqrt(stiffness * m_eff); }
};

// ---------------------------------------------------------------- tangential stiffness parts
// The tangential force is an elastic spring on the accumulated tangential displacement xi (the
// contact history), plus an optional dashpot, capped by Coulomb friction |F_t| <= mu F_n (law.hpp).

/// Constant tangential stiffness k_t (our default 2/7 k_n: then the tangential and normal
/// oscillation periods of two grains coincide).
struct LinearTangential {
  double k = 5000.0 * 2.0 / 7.0;  ///< k_t [m g / d]
  double stiffness(double /*delta*/, double /*r_eff*/) const { return k; }
  double peak_stiffness(double /*m_eff*/, double /*r_eff*/, double /*v*/) const { return k; }
};

/// Mindlin's no-slip tangential stiffness k_t = 8 G* sqrt(R* delta), G* = G / (2 (2 - nu)) with
/// G = E / (2 (1 + nu)) for two grains of one material.
struct MindlinTangential {
  double g_eff = 1.0;  ///< G* [m g / d^2]
  double stiffness(double delta, double r_eff) const { return 8.0 * g_eff * std::sqrt(r_eff * delta); }
};

// ---------------------------------------------------------------- rolling-resistance parts

/// No rolling resistance.
struct NoRolling {
  static constexpr bool enabled = false;
};

/// Elastic-plastic spring-dashpot rolling resistance (Ai, Chen, Rotter & Ooi 2011, "type C"):
/// a rolling spring on the accumulated rolling displacement xi_r = integral R* (omega_i - omega_j) x n dt,
/// stiffness k_r = 2.25 mu_r^2 k_n (so that the moment-angle stiffness is 2.25 k_n mu_r^2 R*^2),
/// capped so that the rolling moment never exceeds mu_r R* F_n. Optional dashpot gamma_r.
struct ElasticPlasticRolling {
  static constexpr bool enabled = true;
  double mu = 0.1;       ///< rolling friction coefficient mu_r [-]
  double damping = 0.0;  ///< gamma_r [m sqrt(g/d)]
  double stiffness(double normal_stiffness) const { return 2.25 * mu * mu * normal_stiffness; }
};

}  // namespace sed::contact
