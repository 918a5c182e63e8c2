#pragma once
// "linear": the paper's spring-dashpot (Duran et al. 2012): a linear normal spring k_n, a dashpot
// (gamma_n, or set from a restitution coefficient, then exact for every pair and impact speed), a
// linear tangential spring k_t = tangential_stiffness_ratio k_n capped by Coulomb friction, and
// rolling resistance when rolling_friction > 0.
#include <cmath>
#include <sstream>

#include "libsed/contact/model.hpp"
#include "libsed/error.hpp"

namespace sed::contact {

struct LinearModel {
  static constexpr const char* name = "linear";
  using Laws = DashpotLaws<LinearSpring, LinearTangential>;

  static Laws make(const ContactOptions& o) {
    LinearSpring normal;
    normal.k = o.normal_stiffness;
    LinearTangential tangential;
    tangential.k = o.tangential_stiffness_ratio * o.normal_stiffness;
    return compose_dashpot(o, normal, tangential, 1.0);
  }

  /// The damped oscillator's half period pi / sqrt(k/m* - (gamma/(2 m*))^2); an overdamped pair
  /// (no rebound) is refused.
  static double contact_time(const ContactOptions& o, const Pair& p) {
    const double w0 = std::sqrt(o.normal_stiffness / p.m_eff);
    const double eta = o.uses_restitution() ? RestitutionDamping::beta(o.restitution) * w0
                                            : o.normal_damping / (2.0 * p.m_eff);
    if (eta >= w0) {
      std::ostringstream m;
      m << "contact.normal_damping = " << o.normal_damping << " overdamps a contact between grains of diameter "
        << p.d_i << " and " << p.d_j << ": must be < 2 sqrt(k_n m*) = " << 2.0 * std::sqrt(o.normal_stiffness * p.m_eff)
        << " (m sqrt(g/d))";
      throw ParameterError(m.str());
    }
    return pi / std::sqrt(w0 * w0 - eta * eta);
  }

  /// v sqrt(m*/k_n).
  static double max_overlap(const ContactOptions& o, const Pair& p, double v) {
    return v * std::sqrt(p.m_eff / o.normal_stiffness);
  }

  static ImpactStiffness impact_stiffness(const ContactOptions& o, const Pair& p) {
    const double k = o.normal_stiffness;
    const double zeta = o.uses_restitution() ? RestitutionDamping::beta(o.restitution)
                                             : o.normal_damping / (2.0 * std::sqrt(k * p.m_eff));
    return {k, o.tangential_stiffness_ratio * k, zeta};
  }

  static StiffnessKnob stiffness_knob(const ContactOptions& o) {
    return {"contact.normal_stiffness", o.normal_stiffness, 2.0};
  }
};

}  // namespace sed::contact
