#pragma once
// String-keyed registry of contact laws: contact::make(options) and contact::names().
//   "linear"        the paper's spring-dashpot (Duran et al. 2012): LinearSpring + dashpot
//                   (coefficient or restitution) + LinearTangential + Coulomb (linear.hpp).
//   "hertz-mindlin" HertzSpring + dashpot + MindlinTangential + Coulomb (hertz_mindlin.hpp).
// Either takes the rolling-resistance part when rolling_friction > 0.
// Adding a law: one header with its model struct (model.hpp says what it provides), included
// and named in the registry below.
#include <string>
#include <tuple>
#include <type_traits>
#include <variant>
#include <vector>

#include "libsed/contact/model.hpp"
#include "libsed/contact/options.hpp"
// The models, one header each, named in the registry below.
#include "libsed/contact/hertz_mindlin.hpp"
#include "libsed/contact/linear.hpp"

namespace sed::contact {

/// A list of contact models; `variant` holds every law they build, each type once.
template <class... Models>
struct ModelList;

namespace detail {
template <class Variant, class... Laws>
struct append_unique;
template <class... Have>
struct append_unique<std::variant<Have...>> {
  using type = std::variant<Have...>;
};
template <class... Have, class Next, class... Rest>
struct append_unique<std::variant<Have...>, Next, Rest...> {
  using type = typename append_unique<std::conditional_t<(std::is_same_v<Next, Have> || ...), std::variant<Have...>,
                                                         std::variant<Have..., Next>>,
                                      Rest...>::type;
};
template <class Variant, class... LawVariants>
struct join;
template <class Variant>
struct join<Variant> {
  using type = Variant;
};
template <class Variant, class... Laws, class... Rest>
struct join<Variant, std::variant<Laws...>, Rest...> {
  using type = typename join<typename append_unique<Variant, Laws...>::type, Rest...>::type;
};
}  // namespace detail

template <class... Models>
struct ModelList {
  using variant = typename detail::join<std::variant<>, typename Models::Laws...>::type;
  using models = std::tuple<Models...>;
};

/// The registry: every contact model (its name, laws and numbers come from its struct).
using ContactModels = ModelList<LinearModel, HertzMindlinModel>;

/// The chosen law; simulation code std::visit's it once per step, never per contact.
using ContactModel = ContactModels::variant;

std::vector<std::string> names();
/// Validates the options and builds the law; an unknown name lists the valid ones.
ContactModel make(const ContactOptions& options);

/// Duration of a binary head-on contact of a free grain of diameter d_i (mass d_i^3) with a free
/// grain of diameter d_j, or with a fixed partner (infinite mass) of diameter d_j [sqrt(d/g)]:
/// linear: pi / sqrt(k/m* - (gamma/(2 m*))^2) (throws ParameterError if overdamped);
/// Hertz: 2.943 delta_max / v at the reference velocity (undamped).
double binary_contact_time(const ContactOptions& options, double d_i, double d_j, bool fixed_partner = false);
/// Largest stable velocity-Verlet step for the stiffest binary contact between two grains of
/// diameter d_min: 2/omega (sqrt(1 + zeta^2) - zeta) for the damped normal mode, 2/omega for the
/// tangential (with rotation) and rolling modes [sqrt(d/g)].
double stability_time_step(const ContactOptions& options, double d_min);
/// Largest overlap [d] of an undamped head-on impact of two free grains of diameter d at relative
/// speed v [sqrt(g d)]: v sqrt(m*/k_n) (linear), (15 m* v^2 / (16 E* sqrt(R*)))^(2/5) (Hertz).
double impact_overlap(const ContactOptions& options, double d, double v);
/// The option that stiffens the chosen law's contacts (for advice on too soft a scene).
StiffnessKnob stiffness_knob(const ContactOptions& options);

}  // namespace sed::contact
