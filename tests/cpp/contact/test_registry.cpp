// The contact-law registry: built from the model structs (names, laws, numbers), each law type
// held once, and each model's stiffness knob consistent with its own impact overlap.
#include <algorithm>
#include <cmath>
#include <string>
#include <variant>

#include "../catch_compat.hpp"
#include "libsed/contact/registry.hpp"

using namespace sed::contact;

TEST_CASE("contact registry: names and laws come from the model list, each law type once", "[contact]") {
  static_assert(std::variant_size_v<ModelList<LinearModel>::variant> == 4);
  static_assert(std::variant_size_v<ModelList<LinearModel, LinearModel>::variant> == 4, "a law type is held once");
  static_assert(std::variant_size_v<ContactModel> >= 8);
  const auto n = names();
  CHECK(std::find(n.begin(), n.end(), "linear") != n.end());
  CHECK(std::find(n.begin(), n.end(), "hertz-mindlin") != n.end());
  CHECK(std::is_sorted(n.begin(), n.end()));

  ContactOptions o;
  o.normal_stiffness = 2e4;
  o.tangential_stiffness_ratio = 0.5;
  o.friction = 0.4;
  auto plain = make(o);
  REQUIRE(std::holds_alternative<Law<LinearSpring, ConstantDamping, LinearTangential, NoRolling>>(plain));
  const auto& law = std::get<Law<LinearSpring, ConstantDamping, LinearTangential, NoRolling>>(plain);
  CHECK(law.normal.k == 2e4);
  CHECK(law.tangential.k == 1e4);
  CHECK(law.damping.gamma == o.normal_damping);
  CHECK(law.friction == 0.4);

  o.restitution = 0.5;
  o.rolling_friction = 0.1;
  o.rolling_damping = 0.2;
  auto rolling = make(o);
  using RestRoll = Law<LinearSpring, RestitutionDamping, LinearTangential, ElasticPlasticRolling>;
  REQUIRE(std::holds_alternative<RestRoll>(rolling));
  const auto& r = std::get<RestRoll>(rolling);
  CHECK(r.damping.factor == Approx(2.0 * RestitutionDamping::beta(0.5)));
  CHECK(r.rolling.mu == 0.1);
  CHECK(r.rolling.damping == 0.2);
  CHECK(r.friction == 0.4);

  o.law = "hertz-mindlin";
  auto hertz = make(o);
  using HertzRestRoll = Law<HertzSpring, RestitutionDamping, MindlinTangential, ElasticPlasticRolling>;
  REQUIRE(std::holds_alternative<HertzRestRoll>(hertz));
  const auto& h = std::get<HertzRestRoll>(hertz);
  CHECK(h.normal.e_eff == Approx(o.young_modulus / (2.0 * (1.0 - 0.09))));
  CHECK(h.damping.factor == Approx(2.0 * std::sqrt(5.0 / 6.0) * RestitutionDamping::beta(0.5)));
}

TEST_CASE("contact registry: each law's stiffness knob scales its own impact overlap", "[contact]") {
  // The advice for a too-soft scene multiplies the knob by (overlap / target)^exponent: that is
  // right only if the overlap goes as value^(-1/exponent).
  for (const std::string law : names()) {
    ContactOptions o;
    o.law = law;
    const StiffnessKnob knob = stiffness_knob(o);
    const double before = impact_overlap(o, 1.0, 5.0);
    (std::string(knob.field) == "contact.young_modulus" ? o.young_modulus : o.normal_stiffness) *= 16.0;
    const double after = impact_overlap(o, 1.0, 5.0);
    INFO(law << ": " << knob.field);
    CHECK(std::string(knob.field).rfind("contact.", 0) == 0);
    CHECK(after / before == Approx(std::pow(16.0, -1.0 / knob.overlap_exponent)).epsilon(1e-12));
  }
}
