#include "libsed/scene.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "libsed/error.hpp"

namespace sed {

namespace {

// The DEM options a run of `scene` on a bed in `domain` uses (build_run): its own, with that box
// and the bed's contact law and, with the fluid `f`, the fluid's density ratio, column height and
// slope (tilted gravity).
SimulationOptions run_options(const Scene& scene, const DomainOptions& domain, const fluid::FluidOptions& f) {
  SimulationOptions o = scene.simulation;
  o.domain = domain;
  o.contact = scene.bed.contact;
  if (scene.with_fluid) {
    if (f.slope > 0.0) {  // the grains' gravity tilted with the bed: (sin, 0, -cos)
      o.gravity_x = f.slope;
      o.gravity_y = 0.0;
      o.gravity_z = -std::sqrt(1.0 - f.slope * f.slope);
    }
    o.domain.height_z = std::max(o.domain.height_z, f.height);
    o.density_ratio = f.density_ratio;
  }
  return o;
}

// Throws ParameterError unless `settings` is one of scene_settings_names().
void check_settings(const std::string& settings) {
  const std::vector<std::string> levels = scene_settings_names();
  if (std::find(levels.begin(), levels.end(), settings) == levels.end())
    throw unknown_name_error("settings", settings, levels);
}

}  // namespace

void Scene::validate() const {
  if (!settings.empty()) check_settings(settings);  // "" for a scene built by hand
  bed.validate();
  check_range("launch_speed", launch_speed, 0.0, 100.0, true, true, "sqrt(g d)");
  check_range("launch_fraction", launch_fraction, 0.0, 1.0, false, true);
  if (with_fluid) {
    fluid.validate();
    const bool open_channel = fluid.top == "free-surface" && fluid.water_depth > 0.0;
    if (open_channel && bed.thickness + fluid.water_depth + 2.0 > bed.domain.height_z)
      throw ParameterError("fluid.water_depth = " + detail::format_value(fluid.water_depth) + " d over a " +
                           detail::format_value(bed.thickness) + " d bed does not fit in the box height bed.domain.height_z = " +
                           detail::format_value(bed.domain.height_z) + " d");
    if (!open_channel && fluid.height > bed.domain.height_z + 1e-12)
      throw ParameterError("fluid.height = " + detail::format_value(fluid.height) +
                           " d exceeds the box height bed.domain.height_z = " +
                           detail::format_value(bed.domain.height_z) + " d: the fluid column must fit in the box");
    const double minimum = bed.thickness + 4.0;
    if (!open_channel && bed.grains == 0 && fluid.height < minimum)
      throw ParameterError("fluid.height = " + detail::format_value(fluid.height) + " d is below the bed (" +
                           detail::format_value(bed.thickness) + " d thick): it must be at least " +
                           detail::format_value(minimum) + " d");
  }
  // The DEM options as the run will use them, checked here rather than after the bed is prepared;
  // their fields are named as a scene spells them (simulation.skin, simulation.sleep.speed, ...).
  try {
    run_options(*this, bed.domain, fluid).validate(bed.grain_size.min_diameter(), bed.grain_size.max_diameter());
  } catch (const ParameterError& e) {
    throw ParameterError(std::string("simulation.") + e.what());
  }
}

std::vector<std::string> scene_preset_names() { return fluid::preset_names(); }
std::vector<std::string> scene_size_names() { return {"paper", "small"}; }
std::vector<std::string> scene_settings_names() { return {"paper", "accurate", "fast"}; }

namespace {

// Contacts `factor` times as stiff, each pair keeping its restitution: a fixed dashpot scales with
// the square root of the stiffness (a law set by its restitution keeps it by itself).
void scale_stiffness(contact::ContactOptions& c, double factor) {
  c.normal_stiffness *= factor;
  if (!c.uses_restitution()) c.normal_damping *= std::sqrt(factor);
}

// The numerical settings of scene_preset (see scene.hpp) on a preset's scene.
void apply_settings(Scene& s, const std::string& settings) {
  if (settings == "accurate") {
    scale_stiffness(s.bed.contact, ACCURATE_STIFFNESS_FACTOR);
    s.simulation.time_step_fraction = ACCURATE_TIME_STEP_FRACTION;
    s.fluid.update_interval = ACCURATE_UPDATE_INTERVAL;
  } else if (settings == "fast") {
    if (s.preset != "paper-water")
      throw ParameterError("settings = 'fast' is not measured for " + s.preset +
                           " (bench/accuracy.py has measured it for paper-water only): use 'paper' or 'accurate'");
    scale_stiffness(s.bed.contact, FAST_STIFFNESS_FACTOR);
    s.simulation.time_step_fraction = FAST_TIME_STEP_FRACTION;
    s.fluid.update_interval = FAST_UPDATE_INTERVAL;
    s.simulation.sleep.enabled = FAST_SLEEP;
    if (s.size == "paper") {
      s.bed.domain.length_x = FAST_PAPER_LENGTH_X;
      s.bed.thickness = FAST_PAPER_BED_THICKNESS;
    }
  }
}

}  // namespace

Scene scene_preset(const std::string& name, double shields, const std::string& size, const std::string& settings) {
  check_positive("shields", shields);
  if (size != "small" && size != "paper") throw unknown_name_error("size", size, scene_size_names());
  check_settings(settings);
  Scene s;
  s.preset = name;
  s.size = size;
  s.settings = settings;
  s.fluid = fluid::preset(name, shields);
  const bool paper = size == "paper", air = name == "paper-air";
  s.bed.domain.width_y = 1.0;
  if (paper) {
    s.bed.domain.length_x = 1000.0;
    s.bed.thickness = 11.0;
    s.fluid.height = air ? 1000.0 : 200.0;
  } else {
    s.bed.domain.length_x = air ? 200.0 : 40.0;
    s.bed.thickness = air ? 4.0 : 6.0;
    s.fluid.height = air ? 300.0 : 60.0;
  }
  s.bed.domain.height_z = s.fluid.height;
  s.fluid.column = "steady";  // the paper's model
  if (air) {
    // The fastest impacts set the stiffness (see scene.hpp): 6e4 keeps those of developed saltation
    // near threshold (up to ~50 sqrt(g d)) below 2/3 of the stop; above Shields 0.09 the stiffness
    // grows with the Shields number as before (the early impacts speed up with u*). From Shields
    // ~0.04 on this draws a SoftContactWarning (ImpactEstimate: 10 u*): there the measured largest
    // overlaps, 0.16 to 0.20 d, came near the stop of the smallest grains (0.2 d).
    s.bed.contact.normal_stiffness = std::max(6e4, 2e4 * shields / 0.03);
    s.bed.contact.restitution = 0.86;
    s.launch_speed = 10.0;
    s.launch_fraction = 1.0 / 16.0;
    // saltating grains fly at up to ~45 sqrt(g d): the few hundred fast ones need searching every
    // few steps. With the whole list rebuilt each time, a 0.5 d skin was best (every 10 steps
    // rather than 4 at 0.2 d); searching only the moved grains (neighbour_rebuild = "moved") makes
    // that cheap, and 0.3 d, with fewer pairs to test, is best (developed saltation, paper size,
    // Shields 0.01, 1 thread: 0.2 d 5.3e6, 0.3 d 6.6e6, 0.5 d 5.9e6 particle-steps/s;
    // bench/scenes.py --from ... --skin)
    s.simulation.skin = 0.3;
  }
  apply_settings(s, settings);
  s.validate();
  return s;
}

namespace {

ImpactEstimate estimate_impacts(const SimulationOptions& o, const fluid::FluidOptions& f, bool with_fluid) {
  ImpactEstimate e;
  const contact::StiffnessKnob knob = contact::stiffness_knob(o.contact);
  e.stiffness_field = knob.field;
  e.stiffness = knob.value;
  e.overlap_exponent = knob.overlap_exponent;
  e.stop = o.max_overlap_fraction;
  if (!with_fluid) return e;
  e.ustar = f.ustar();
  e.typical_speed = TYPICAL_IMPACT_FACTOR * e.ustar;
  e.fastest_speed = FASTEST_IMPACT_FACTOR * e.ustar;
  e.typical_overlap = contact::impact_overlap(o.contact, 1.0, e.typical_speed);
  e.fastest_overlap = contact::impact_overlap(o.contact, 1.0, e.fastest_speed);
  return e;
}

// An open channel's Shields number follows from its slope and water depth.
fluid::FluidOptions run_fluid(const Scene& scene) {
  fluid::FluidOptions f = scene.fluid;
  if (scene.with_fluid && f.top == "free-surface" && f.water_depth > 0.0)
    f.shields = f.slope * f.water_depth / (f.density_ratio - 1.0);
  return f;
}

// Refused before the first step: contacts too soft for the typical impacts the flow will drive.
// The advice keeps those near 10 % and the fastest of a long run near 2/3 of the stop (the larger
// of the two; the second with the default stop), so that it draws no SoftContactWarning.
void check_typical_impacts(const ImpactEstimate& e, const fluid::FluidOptions& f) {
  if (e.typical_overlap < e.stop) return;
  const double for_typical = e.stiffness * std::pow(e.typical_overlap / 0.1, e.overlap_exponent);
  const double for_fastest = e.stiffness_for_fastest(2.0 / 3.0 * e.stop);
  const double needed = std::max(for_typical, for_fastest);
  std::ostringstream m;
  m << e.stiffness_field << " = " << e.stiffness << " is too soft for this scene: with u* = " << e.ustar
    << " sqrt(g d) (Shields " << f.shields << ", s = " << f.density_ratio << ") saltating grains hit the bed at about "
    << TYPICAL_IMPACT_FACTOR << " u* = " << e.typical_speed << " sqrt(g d) and would overlap by "
    << 100.0 * e.typical_overlap << " % of d (a run stops at " << 100.0 * e.stop << " %); use " << e.stiffness_field
    << " >= " << needed;
  if (for_fastest >= for_typical)
    m << " (the fastest impacts of a long run, at about " << FASTEST_IMPACT_FACTOR
      << " u*, then overlap near 2/3 of the stop, typical ones less)";
  else
    m << " (typical impacts then overlap near 10 % of d, the fastest of a long run less than 2/3 of the stop)";
  m << ", with the time step following from it";
  throw ParameterError(m.str());
}

// Built, with a warning: the fastest impacts of a long run would reach the stop.
std::string fastest_impacts_warning(const ImpactEstimate& e) {
  if (e.fastest_overlap < e.stop) return "";
  std::ostringstream m;
  m << e.stiffness_field << " = " << e.stiffness << " may be too soft for a long run of this scene: over hundreds "
    << "of sqrt(d/g) of developed transport the fastest impacts and pile-ups overlap like two grains meeting head-on "
    << "at about " << FASTEST_IMPACT_FACTOR << " u* = " << e.fastest_speed << " sqrt(g d), by " << 100.0 * e.fastest_overlap
    << " % of d, and a run stops at " << 100.0 * e.stop << " % (of the smaller grain); use " << e.stiffness_field
    << " >= " << e.stiffness_for_fastest(2.0 / 3.0 * e.stop) << " to keep them near 2/3 of that, with the time "
    << "step following from it (a short run may well finish)";
  return m.str();
}

}  // namespace

SceneRun build_run(const Scene& scene) {
  scene.validate();
  return build_run(scene, prepare_bed(scene.bed));
}

SceneRun build_run(const Scene& scene, const Bed& bed) {
  scene.validate();
  SceneRun run;
  run.bed = bed;
  fluid::FluidOptions f = run_fluid(scene);
  if (scene.with_fluid && f.top == "free-surface" && f.water_depth > 0.0) {
    // an open channel: the water surface water_depth above this bed
    f.height = bed.surface_height + f.water_depth;
    f.validate();
  }
  const SimulationOptions o = run_options(scene, bed.domain, f);
  // after scene.validate(): a NaN or zero max_overlap_fraction is named as such, not as a soft contact
  const ImpactEstimate impacts = estimate_impacts(o, f, scene.with_fluid);
  if (scene.with_fluid) check_typical_impacts(impacts, f);
  run.soft_contact_warning = fastest_impacts_warning(impacts);
  Grains grains = bed.grains;
  if (scene.launch_speed > 0.0) {
    std::vector<std::size_t> top;
    for (std::size_t i = 0; i < grains.size(); ++i)
      if (!grains.fixed[i] && grains.z[i] > bed.surface_height - 1.0) top.push_back(i);
    std::stable_sort(top.begin(), top.end(), [&](std::size_t a, std::size_t b) { return grains.x[a] < grains.x[b]; });
    const auto every = static_cast<std::size_t>(std::max(1.0, std::round(1.0 / scene.launch_fraction)));
    for (std::size_t k = 0; k < top.size(); k += every) {
      grains.vx[top[k]] = scene.launch_speed;
      grains.vz[top[k]] = 0.5 * scene.launch_speed;
    }
  }
  run.simulation = std::make_unique<Simulation>(o, std::move(grains));
  if (scene.with_fluid) {
    run.fluid = std::make_shared<fluid::CoupledFluid>(f, bed.domain.area());
    run.simulation->add_force_term(run.fluid);
  }
  return run;
}

double ImpactEstimate::stiffness_for_fastest(double target) const {
  check_positive("target", target, "d");
  if (!(fastest_overlap > 0.0))
    throw ParameterError("stiffness_for_fastest: this scene has no fluid, so no impacts are estimated (u* = 0); "
                         "any stiffness meets them");
  return stiffness * std::pow(fastest_overlap / target, overlap_exponent);
}

ImpactEstimate estimate_impacts(const Scene& scene) {
  scene.validate();
  const fluid::FluidOptions f = run_fluid(scene);
  return estimate_impacts(run_options(scene, scene.bed.domain, f), f, scene.with_fluid);
}

}  // namespace sed
