// pybind11 bindings: libsed types, zero-copy numpy views, errors. No physics here.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <type_traits>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "libsed/bed.hpp"
#include "libsed/contact/registry.hpp"
#include "libsed/distribution.hpp"
#include "libsed/drag/drag_term.hpp"
#include "libsed/domain.hpp"
#include "libsed/error.hpp"
#include "libsed/fluid/coupled_fluid.hpp"
#include "libsed/fluid/steady_column.hpp"
#include "libsed/io/bed_file.hpp"
#include "libsed/scene.hpp"
#include "libsed/simulation.hpp"
#include "libsed/units.hpp"
#include "libsed/version.hpp"

namespace py = pybind11;
using namespace sed;

// Whatever Python passed for a parameter of type D, taken as it is (the load always succeeds) so that
// `checked` below can refuse a value of another type with a ParameterError that names the parameter,
// instead of pybind11's "incompatible function arguments" listing. Signatures and stubs still show D.
template <class D>
struct python_value {
  py::handle value;
};
namespace pybind11::detail {
template <class D>
struct type_caster<python_value<D>> {
  PYBIND11_TYPE_CASTER(python_value<D>, make_caster<D>::name);
  bool load(handle source, bool) {
    value.value = source;
    return true;
  }
};
}  // namespace pybind11::detail

namespace {

// A numpy array viewing a std::vector owned by `owner` (kept alive by the array). Grains exposed to
// Python never change size (no add/resize from Python, Bed.grains read-only), so the buffer
// outlives the view. Properties that must stay consistent with each other are read-only views.
template <class T, class A>
py::array_t<T> view(std::vector<T, A>& v, py::handle owner, bool writeable = true) {
  py::array_t<T> a({v.size()}, {sizeof(T)}, v.data(), owner);
  if (!writeable) a.attr("setflags")(py::arg("write") = false);
  return a;
}

template <class T>
std::vector<T> to_vector(py::array_t<T, py::array::c_style | py::array::forcecast> a, const char* name) {
  if (a.ndim() != 1) throw ParameterError(std::string(name) + ": expected a 1-D array");
  return std::vector<T>(a.data(), a.data() + a.size());
}

// A 1-D array of numbers from a list or an array of integers or floats (with flags, of bools too),
// or a ParameterError: numpy would also convert strings ("1.5") and bools to floats.
std::vector<double> numbers(py::handle value, const char* name, bool flags = false) {
  using array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const auto wrong = [&] {
    return ParameterError(std::string(name) + " = " + py::repr(value).cast<std::string>() +
                          " has the wrong type: expected a 1-D array of numbers" + (flags ? " or bools" : ""));
  };
  py::object given;
  try {
    given = py::module_::import("numpy").attr("asarray")(value);  // (numpy's own ValueError or TypeError)
  } catch (const py::error_already_set& e) {
    if (!e.matches(PyExc_ValueError) && !e.matches(PyExc_TypeError)) throw;
    throw wrong();
  }
  const char kind = given.attr("dtype").attr("kind").cast<std::string>().at(0);
  if (!(kind == 'i' || kind == 'u' || kind == 'f' || (flags && kind == 'b'))) throw wrong();
  return to_vector<double>(given.cast<array>(), name);
}

// Copies (not views) for checkpoints.
template <class T, class A>
py::array_t<T> copy_of(const std::vector<T, A>& v) {
  py::array_t<T> a(v.size());
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

template <class T, class A>
void fill_from(std::vector<T, A>& dst, const py::dict& d, const char* key) {
  if (!d.contains(key)) throw ParameterError(std::string("checkpoint: '") + key + "' is missing");
  const auto v = to_vector<T>(d[key].cast<py::array_t<T, py::array::c_style | py::array::forcecast>>(), key);
  dst.assign(v.begin(), v.end());
}

#define SED_GRAIN_ARRAYS(X) X(x) X(y) X(z) X(vx) X(vy) X(vz) X(wx) X(wy) X(wz) X(fx) X(fy) X(fz) X(tx) X(ty) X(tz) \
  X(diameter) X(mass) X(inv_mass) X(inv_inertia) X(fixed) X(drag_k) X(drag_ux) X(drag_uy) X(drag_uz)
#define SED_HISTORY_ARRAYS(X) X(pair_i) X(pair_j) X(shift_x) X(shift_y) X(tangential_x) X(tangential_y) \
  X(tangential_z) X(rolling_x) X(rolling_y) X(rolling_z) X(wall_tangential_x) X(wall_tangential_y) \
  X(wall_tangential_z) X(wall_rolling_x) X(wall_rolling_y) X(wall_rolling_z)
#define SED_FLUID_ARRAYS(X) X(u) X(tau) X(mixing_length) X(phi) X(conductance) X(grain_velocity) X(dtau_dz) \
  X(sum_volume) X(sum_conductance) X(sum_conductance_velocity) X(column_u)
#define SED_FLUID_SCALARS(X) X(column_time) X(column_step) X(last_update_time) X(time)
#define SED_FLUID_COUNTS(X) X(samples) X(calls) X(updates)

py::dict grains_state(const Grains& g) {
  py::dict d;
#define X(name) d[#name] = copy_of(g.name);
  SED_GRAIN_ARRAYS(X)
#undef X
  if (!g.sleep_state.empty()) {  // only with sleeping on (a checkpoint without them: all awake)
    d["sleep_state"] = copy_of(g.sleep_state);
    d["sleep_clock"] = copy_of(g.sleep_clock);
  }
  return d;
}

Grains grains_from_state(const py::dict& d) {
  Grains g;
#define X(name) fill_from(g.name, d, #name);
  SED_GRAIN_ARRAYS(X)
#undef X
  if (d.contains("sleep_state") && d.contains("sleep_clock")) {
    fill_from(g.sleep_state, d, "sleep_state");
    fill_from(g.sleep_clock, d, "sleep_clock");
  }
  return g;
}

// --- values given from Python, checked for their type before they reach a C++ field

template <class T>
struct is_function : std::false_type {};
template <class R, class... A>
struct is_function<std::function<R(A...)>> : std::true_type {};

// What a field of type D takes, in the words of a message ("a number", "a FluidOptions").
template <class D>
std::string expected_kind() {
  if constexpr (std::is_same_v<D, bool>) return "true or false";
  else if constexpr (std::is_floating_point_v<D>) return "a number";
  else if constexpr (std::is_integral_v<D> && std::is_unsigned_v<D>) return "a non-negative integer";
  else if constexpr (std::is_integral_v<D>) return "an integer";
  else if constexpr (std::is_same_v<D, std::string>) return "a string";
  else if constexpr (is_function<D>::value) return "a function";
  else return "a " + py::type::of<D>().attr("__name__").template cast<std::string>();
}

// True or False (Python's or numpy's): the only values a flag takes, and never a number's.
bool is_flag(py::handle value) {
  // numpy.bool_, looked up once and kept for the life of the process (never released)
  static const py::handle numpy_bool = py::object(py::module_::import("numpy").attr("bool_")).release();
  return PyBool_Check(value.ptr()) || py::isinstance(value, numpy_bool) ||
         (py::isinstance<py::array>(value) && value.attr("dtype").attr("kind").cast<std::string>() == "b");
}

// An array that is not a single value (numpy converts a one-element array to a float, or fails
// with its own TypeError for an integer): never a parameter's value.
bool is_array_of_values(py::handle value) {
  return py::isinstance<py::array>(value) && py::reinterpret_borrow<py::array>(value).ndim() != 0;
}

// `value` as a D, or a ParameterError "<what> = <repr> has the wrong type: expected <kind>" (the
// words of pysed._options.as_float): a flag takes only True or False, a number or an integer
// never a flag, an integer never anything but an integer (no float, Fraction or Decimal is
// truncated), a string only a str, a struct only its own class. Never pybind11's signature listing.
template <class D>
D checked(py::handle value, const std::string& what) {
  const auto shown = [&] { return what + " = " + py::repr(value).cast<std::string>(); };
  const auto wrong = [&] { return ParameterError(shown() + " has the wrong type: expected " + expected_kind<D>()); };
  if constexpr (std::is_same_v<D, bool>) {
    if (!is_flag(value) || is_array_of_values(value)) throw wrong();
  } else if constexpr (std::is_integral_v<D>) {
    if (is_flag(value) || is_array_of_values(value) || !PyIndex_Check(value.ptr())) throw wrong();
    const auto index = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));  // a Python int
    if (!index) throw py::error_already_set();
    py::detail::make_caster<D> integer;
    if (!integer.load(index, /*convert=*/false)) {
      PyErr_Clear();
      throw ParameterError(shown() + " is invalid: must be in [" + std::to_string(std::numeric_limits<D>::min()) +
                           ", " + std::to_string(std::numeric_limits<D>::max()) + "]");
    }
    return py::detail::cast_op<D>(integer);
  } else if constexpr (std::is_arithmetic_v<D>) {
    if (is_flag(value) || is_array_of_values(value)) throw wrong();
  } else if constexpr (std::is_same_v<D, std::string>) {
    if (!py::isinstance<py::str>(value)) throw wrong();
  } else if constexpr (!is_function<D>::value) {
    if (!py::isinstance<D>(value)) throw wrong();
  }
  try {
    return value.cast<D>();
  } catch (const py::cast_error&) {
    throw wrong();
  }
}

// py::class_ whose def_field is def_readwrite with a checked setter: `options.shields = "a"` is a
// ParameterError naming FluidOptions.shields and what it takes.
template <class T>
class checked_class : public py::class_<T> {
 public:
  using py::class_<T>::class_;

  template <class... Args>
  checked_class& def(Args&&... args) {
    py::class_<T>::def(std::forward<Args>(args)...);
    return *this;
  }

  template <class D, class... Extra>
  checked_class& def_field(const char* name, D T::*member, const Extra&... extra) {
    const std::string what = this->attr("__name__").template cast<std::string>() + "." + name;
    py::cpp_function get([member](const T& self) -> const D& { return self.*member; }, py::is_method(*this));
    py::cpp_function set([member, what](T& self, python_value<D> given) { self.*member = checked<D>(given.value, what); },
                         py::is_method(*this));
    this->def_property(name, get, set, py::return_value_policy::reference_internal, extra...);
    return *this;
  }
};

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "pysed._core: the libsed C++ core (use the pysed package, not this module)";
  m.attr("__version__") = version();

  static py::exception<ParameterError> parameter_error(m, "ParameterError", PyExc_ValueError);
  static py::exception<InstabilityError> instability_error(m, "InstabilityError", PyExc_RuntimeError);
  static py::exception<IoError> io_error(m, "IoError", PyExc_OSError);
  static py::exception<fluid::SolverError> solver_error(m, "SolverError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ParameterError& e) {
      py::set_error(parameter_error, e.what());
    } catch (const InstabilityError& e) {
      py::set_error(instability_error, e.what());
    } catch (const IoError& e) {
      py::set_error(io_error, e.what());
    } catch (const fluid::SolverError& e) {
      py::set_error(solver_error, e.what());
    }
  });

  py::class_<UnitSystem>(m, "UnitSystem", "SI <-> reduced units (d, g, m = pi/6 rho_p d^3); fields fixed at construction")
      .def(py::init([](python_value<double> d, python_value<double> rho_p, python_value<double> rho_f,
                       python_value<double> nu, python_value<double> g) {
             UnitSystem u;
             u.diameter_m = checked<double>(d.value, "UnitSystem.diameter_m");
             u.grain_density = checked<double>(rho_p.value, "UnitSystem.grain_density");
             u.fluid_density = checked<double>(rho_f.value, "UnitSystem.fluid_density");
             u.kinematic_viscosity = checked<double>(nu.value, "UnitSystem.kinematic_viscosity");
             u.gravity = checked<double>(g.value, "UnitSystem.gravity");
             u.validate();
             return u;
           }),
           py::arg("diameter_m") = 1e-3, py::arg("grain_density") = 2650.0, py::arg("fluid_density") = 1000.0,
           py::arg("kinematic_viscosity") = 1e-6, py::arg("gravity") = 9.81,
           "d [m], rho_p and rho_f [kg/m^3], nu [m^2/s], g [m/s^2]")
      .def_readonly("diameter_m", &UnitSystem::diameter_m)
      .def_readonly("grain_density", &UnitSystem::grain_density)
      .def_readonly("fluid_density", &UnitSystem::fluid_density)
      .def_readonly("kinematic_viscosity", &UnitSystem::kinematic_viscosity)
      .def_readonly("gravity", &UnitSystem::gravity)
      .def("validate", &UnitSystem::validate)
      .def("length", &UnitSystem::length)
      .def("time", &UnitSystem::time)
      .def("velocity", &UnitSystem::velocity)
      .def("mass", &UnitSystem::mass)
      .def("force", &UnitSystem::force)
      .def("stiffness", &UnitSystem::stiffness)
      .def("damping", &UnitSystem::damping)
      .def("stress", &UnitSystem::stress)
      .def("inertia", &UnitSystem::inertia)
      .def("angular_velocity", &UnitSystem::angular_velocity)
      .def("density_ratio", &UnitSystem::density_ratio)
      .def("galileo_number", &UnitSystem::galileo_number)
      .def("shields_number", [](const UnitSystem& u, python_value<double> shear_velocity) {
             return u.shields_number(checked<double>(shear_velocity.value, "shear_velocity"));
           }, py::arg("shear_velocity"))
      .def("reduced_viscosity", &UnitSystem::reduced_viscosity);

  checked_class<contact::ContactOptions>(m, "ContactOptions")
      .def(py::init<>())
      .def_field("law", &contact::ContactOptions::law)
      .def_field("normal_stiffness", &contact::ContactOptions::normal_stiffness)
      .def_field("young_modulus", &contact::ContactOptions::young_modulus)
      .def_field("poisson_ratio", &contact::ContactOptions::poisson_ratio)
      .def_field("reference_velocity", &contact::ContactOptions::reference_velocity)
      .def_field("normal_damping", &contact::ContactOptions::normal_damping)
      .def_field("restitution", &contact::ContactOptions::restitution)
      .def_field("tangential_stiffness_ratio", &contact::ContactOptions::tangential_stiffness_ratio)
      .def_field("friction", &contact::ContactOptions::friction)
      .def_field("tangential_damping_ratio", &contact::ContactOptions::tangential_damping_ratio)
      .def_field("rolling_friction", &contact::ContactOptions::rolling_friction)
      .def_field("rolling_damping", &contact::ContactOptions::rolling_damping)
      .def("validate", &contact::ContactOptions::validate);

  checked_class<DomainOptions>(m, "DomainOptions")
      .def(py::init<>())
      .def_field("length_x", &DomainOptions::length_x)
      .def_field("width_y", &DomainOptions::width_y)
      .def_field("height_z", &DomainOptions::height_z)
      .def_field("top", &DomainOptions::top)
      .def_field("bottom", &DomainOptions::bottom)
      .def("validate", &DomainOptions::validate, py::arg("max_diameter"));

  checked_class<GrainSizeOptions>(m, "GrainSizeOptions")
      .def(py::init<>())
      .def_field("distribution", &GrainSizeOptions::distribution)
      .def_field("uniform_half_width", &GrainSizeOptions::uniform_half_width)
      .def_field("lognormal_sigma", &GrainSizeOptions::lognormal_sigma)
      .def_field("lognormal_min", &GrainSizeOptions::lognormal_min)
      .def_field("lognormal_max", &GrainSizeOptions::lognormal_max)
      .def("validate", &GrainSizeOptions::validate)
      .def("max_diameter", &GrainSizeOptions::max_diameter)
      .def("min_diameter", &GrainSizeOptions::min_diameter)
      .def("mean_volume", &GrainSizeOptions::mean_volume);

  checked_class<SleepOptions>(m, "SleepOptions",
                           "Grain sleeping: grains slower than speed [sqrt(g d)] for duration [sqrt(d/g)] sleep "
                           "(velocity 0, no contact work with other sleeping or fixed grains) until a grain touching "
                           "them moves faster than speed or the fluid's drag at rest exceeds drag_fraction of their "
                           "buoyant weight")
      .def(py::init<>())
      .def_field("enabled", &SleepOptions::enabled)
      .def_field("speed", &SleepOptions::speed)
      .def_field("duration", &SleepOptions::duration)
      .def_field("drag_fraction", &SleepOptions::drag_fraction)
      .def_field("pair_scan", &SleepOptions::pair_scan)
      .def("validate", &SleepOptions::validate);

  checked_class<SimulationOptions>(m, "SimulationOptions")
      .def(py::init<>())
      .def_field("domain", &SimulationOptions::domain)
      .def_field("contact", &SimulationOptions::contact)
      .def_field("time_step", &SimulationOptions::time_step)
      .def_field("time_step_fraction", &SimulationOptions::time_step_fraction)
      .def_field("skin", &SimulationOptions::skin)
      .def_field("neighbour_rebuild", &SimulationOptions::neighbour_rebuild,
                     "'moved' (default): search again only the grains that moved more than skin/2; 'all': rebuild "
                     "the whole list")
      .def_field("gravity_x", &SimulationOptions::gravity_x)
      .def_field("gravity_y", &SimulationOptions::gravity_y)
      .def_field("gravity_z", &SimulationOptions::gravity_z)
      .def_field("density_ratio", &SimulationOptions::density_ratio)
      .def_field("threads", &SimulationOptions::threads)
      .def_field("max_overlap_fraction", &SimulationOptions::max_overlap_fraction)
      .def_field("sleep", &SimulationOptions::sleep)
      .def_field("rotation", &SimulationOptions::rotation);

  checked_class<BedOptions>(m, "BedOptions")
      .def(py::init<>())
      .def_field("domain", &BedOptions::domain)
      .def_field("grain_size", &BedOptions::grain_size)
      .def_field("contact", &BedOptions::contact)
      .def_field("grains", &BedOptions::grains)
      .def_field("thickness", &BedOptions::thickness)
      .def_field("kinetic_energy_tolerance", &BedOptions::kinetic_energy_tolerance)
      .def_field("rattler_fraction", &BedOptions::rattler_fraction)
      .def_field("max_time", &BedOptions::max_time)
      .def_field("seed", &BedOptions::seed)
      .def_field("threads", &BedOptions::threads)
      .def("validate", &BedOptions::validate)
      .def("grain_count", &BedOptions::grain_count);

  py::class_<Grains>(m, "Grains", "Structure-of-arrays grain state; array attributes are zero-copy views")
      .def("__len__", &Grains::size)
      .def("state", [](const Grains& g) { return grains_state(g); }, "Copies of every array, by name")
      .def("validate", &Grains::validate)
      .def("kinetic_energy", &Grains::kinetic_energy)
      .def("mobile_count", &Grains::mobile_count)
#define SED_VIEW(name) .def_property_readonly(#name, [](py::object self) { return view(self.cast<Grains&>().name, self); })
      SED_VIEW(x) SED_VIEW(y) SED_VIEW(z) SED_VIEW(vx) SED_VIEW(vy) SED_VIEW(vz) SED_VIEW(wx) SED_VIEW(wy) SED_VIEW(wz)
      SED_VIEW(fx) SED_VIEW(fy) SED_VIEW(fz) SED_VIEW(tx) SED_VIEW(ty) SED_VIEW(tz)
#undef SED_VIEW
#define SED_READONLY_VIEW(name) \
  .def_property_readonly(#name, [](py::object self) { return view(self.cast<Grains&>().name, self, false); })
      SED_READONLY_VIEW(diameter) SED_READONLY_VIEW(mass) SED_READONLY_VIEW(inv_mass) SED_READONLY_VIEW(inv_inertia)
      SED_READONLY_VIEW(fixed) SED_READONLY_VIEW(sleep_state)
#undef SED_READONLY_VIEW
      .def_static("from_arrays", [](python_value<py::array_t<double>> x, python_value<py::array_t<double>> y,
                                    python_value<py::array_t<double>> z, python_value<py::array_t<double>> diameter,
                                    py::object fixed) {
        const auto vx = numbers(x.value, "x"), vy = numbers(y.value, "y"), vz = numbers(z.value, "z"),
                   vd = numbers(diameter.value, "diameter");
        std::vector<std::uint8_t> vf(vx.size(), 0);
        if (!fixed.is_none()) {
          const auto vb = numbers(fixed, "fixed", /*flags=*/true);
          vf.assign(vb.size(), 0);
          for (std::size_t i = 0; i < vb.size(); ++i) {
            if (vb[i] != 0.0 && vb[i] != 1.0)
              throw ParameterError("fixed[" + std::to_string(i) + "] = " + detail::format_value(vb[i]) +
                                   " is invalid: must be 0 or 1 (or a bool)");
            vf[i] = vb[i] != 0.0;
          }
        }
        if (vy.size() != vx.size() || vz.size() != vx.size() || vd.size() != vx.size() || vf.size() != vx.size())
          throw ParameterError("Grains.from_arrays: x, y, z, diameter and fixed must have the same length");
        Grains g;
        for (std::size_t i = 0; i < vx.size(); ++i) g.add(vx[i], vy[i], vz[i], vd[i], vf[i] != 0);
        return g;
      }, py::arg("x"), py::arg("y"), py::arg("z"), py::arg("diameter"), py::arg("fixed") = py::none());

  py::class_<Bed>(m, "Bed", "A settled bed and what its preparation measured")
      .def_static("from_state", [](const DomainOptions& domain, const py::dict& grains, double volume_fraction,
                                   double surface_height, double bottom_height, std::uint64_t seed) {
        Bed b;
        b.domain = domain;
        b.grains = grains_from_state(grains);
        b.volume_fraction = volume_fraction;
        b.surface_height = surface_height;
        b.bottom_height = bottom_height;
        b.seed = seed;
        b.settled = true;
        b.validate();
        return b;
      }, py::arg("domain"), py::arg("grains"), py::arg("volume_fraction"), py::arg("surface_height"),
         py::arg("bottom_height"), py::arg("seed") = 0,
         "A bed from saved arrays (Grains.state()), e.g. the initial bed kept in a run file")
      .def_property_readonly("domain", [](const Bed& b) { return b.domain; })
      .def_property_readonly("grains", [](py::object self) -> Grains& { return self.cast<Bed&>().grains; },
                             py::return_value_policy::reference_internal)
      .def_readonly("seed", &Bed::seed)
      .def_readonly("settled", &Bed::settled)
      .def_readonly("settle_time", &Bed::settle_time)
      .def_readonly("kinetic_energy_per_grain", &Bed::kinetic_energy_per_grain)
      .def_readonly("rattlers", &Bed::rattlers)
      .def_readonly("volume_fraction", &Bed::volume_fraction)
      .def_readonly("surface_height", &Bed::surface_height)
      .def_readonly("bottom_height", &Bed::bottom_height);

  checked_class<drag::DragOptions>(m, "DragOptions")
      .def(py::init<>())
      .def_field("law", &drag::DragOptions::law)
      .def_field("c_inf", &drag::DragOptions::c_inf)
      .def_field("r_c", &drag::DragOptions::r_c)
      .def_field("hindrance_exponent", &drag::DragOptions::hindrance_exponent)
      .def_field("user_re_times_cd", &drag::DragOptions::user_re_times_cd,
                     "law = 'user': a function G(Re) = Re C_d(Re) (for prototyping; not saved in run files)");
  checked_class<fluid::ClosureOptions>(m, "ClosureOptions")
      .def(py::init<>())
      .def_field("closure", &fluid::ClosureOptions::closure)
      .def_field("kappa", &fluid::ClosureOptions::kappa)
      .def_field("gamma", &fluid::ClosureOptions::gamma)
      .def_field("r_c", &fluid::ClosureOptions::r_c)
      .def_field("user_mixing_length", &fluid::ClosureOptions::user_mixing_length,
                     "closure = 'user': a function l(z, u*, nu) (for prototyping; not saved in run files)")
      .def_field("van_driest_a_plus", &fluid::ClosureOptions::van_driest_a_plus);
  checked_class<fluid::FluidOptions>(m, "FluidOptions")
      .def(py::init<>())
      .def_field("density_ratio", &fluid::FluidOptions::density_ratio)
      .def_field("galileo_number", &fluid::FluidOptions::galileo_number)
      .def_field("shields", &fluid::FluidOptions::shields)
      .def_field("drag", &fluid::FluidOptions::drag)
      .def_field("closure", &fluid::FluidOptions::closure)
      .def_field("dz", &fluid::FluidOptions::dz)
      .def_field("height", &fluid::FluidOptions::height)
      .def_field("update_interval", &fluid::FluidOptions::update_interval)
      .def_field("averaging_time", &fluid::FluidOptions::averaging_time)
      .def_field("top", &fluid::FluidOptions::top)
      .def_field("slope", &fluid::FluidOptions::slope)
      .def_field("water_depth", &fluid::FluidOptions::water_depth)
      .def_field("rtol", &fluid::FluidOptions::rtol)
      .def_field("archimedes_shear", &fluid::FluidOptions::archimedes_shear)
      .def_field("column", &fluid::FluidOptions::column)
      .def_field("atol", &fluid::FluidOptions::atol)
      .def_field("linear_solver", &fluid::FluidOptions::linear_solver)
      .def_field("steady_tolerance", &fluid::FluidOptions::steady_tolerance)
      .def("validate", &fluid::FluidOptions::validate)
      .def("rho_f", &fluid::FluidOptions::rho_f)
      .def("nu", &fluid::FluidOptions::nu)
      .def("ustar", &fluid::FluidOptions::ustar);
  py::class_<ForceTerm, std::shared_ptr<ForceTerm>>(m, "ForceTerm").def("name", &ForceTerm::name);
  py::class_<fluid::CoupledFluid, ForceTerm, std::shared_ptr<fluid::CoupledFluid>>(m, "CoupledFluid")
      .def_property_readonly("updates", &fluid::CoupledFluid::updates)
      .def_property_readonly("solve_seconds", &fluid::CoupledFluid::solve_seconds)
      .def("reset_times", &fluid::CoupledFluid::reset_times)
      .def_property_readonly("z", &fluid::CoupledFluid::z)
      .def_property_readonly("u", &fluid::CoupledFluid::u)
      .def_property_readonly("fluid_stress", &fluid::CoupledFluid::fluid_stress)
      .def_property_readonly("mixing_length", &fluid::CoupledFluid::mixing_length)
      .def_property_readonly("phi", &fluid::CoupledFluid::phi)
      .def_property_readonly("conductance", &fluid::CoupledFluid::conductance)
      .def_property_readonly("grain_velocity", &fluid::CoupledFluid::grain_velocity)
      .def_property_readonly("options", [](const fluid::CoupledFluid& f) { return f.options(); })
      .def("state", [](const fluid::CoupledFluid& f) {
        const fluid::FluidState st = f.state();
        py::dict d;
#define X(name) d[#name] = copy_of(st.name);
        SED_FLUID_ARRAYS(X)
#undef X
#define X(name) d[#name] = st.name;
        SED_FLUID_SCALARS(X) SED_FLUID_COUNTS(X)
#undef X
        if (!st.frozen.empty()) {  // only with sleeping on (a checkpoint without them: rebuilt)
          d["frozen_volume"] = copy_of(st.frozen_volume);
          d["frozen_conductance"] = copy_of(st.frozen_conductance);
          d["frozen"] = copy_of(st.frozen);
        }
        return d;
      }, "The fluid's checkpoint state (copies)")
      .def("restore", [](fluid::CoupledFluid& f, const py::dict& d) {
        fluid::FluidState st;
#define X(name) fill_from(st.name, d, #name);
        SED_FLUID_ARRAYS(X)
#undef X
#define X(name) st.name = d[#name].cast<double>();
        SED_FLUID_SCALARS(X)
#undef X
#define X(name) st.name = d[#name].cast<std::size_t>();
        SED_FLUID_COUNTS(X)
#undef X
        if (d.contains("frozen")) {
          fill_from(st.frozen_volume, d, "frozen_volume");
          fill_from(st.frozen_conductance, d, "frozen_conductance");
          fill_from(st.frozen, d, "frozen");
        }
        f.restore(st);
      }, py::arg("state"));
  m.def("fluid_preset", &fluid::preset, py::arg("name"), py::arg("shields"));
  m.def("fluid_preset_names", &fluid::preset_names);
  m.def("fluid_from_si", &fluid::from_si, py::arg("units"), py::arg("shear_velocity"),
        "Fluid options whose s, R and Shields number come from SI units and u* [m/s]");

  py::class_<PhaseTimes>(m, "PhaseTimes")
      .def_readonly("neighbours", &PhaseTimes::neighbours)
      .def_readonly("contacts", &PhaseTimes::contacts)
      .def_readonly("integration", &PhaseTimes::integration)
      .def_readonly("external", &PhaseTimes::external)
      .def("total", &PhaseTimes::total);

  py::class_<Simulation>(m, "Simulation")
      .def(py::init<const SimulationOptions&, Grains>(), py::arg("options"), py::arg("grains"))
      .def("step", &Simulation::step, py::arg("n") = 1, py::call_guard<py::gil_scoped_release>())
      .def("run_until", &Simulation::run_until, py::arg("t"), py::call_guard<py::gil_scoped_release>())
      .def("canonicalize", &Simulation::canonicalize,
           "Rebuilds the neighbour list from positions and contact history alone (what a checkpoint and a "
           "restore do)")
      .def_property_readonly("time", &Simulation::time)
      .def_property_readonly("steps", &Simulation::steps)
      .def_property_readonly("time_step", &Simulation::time_step)
      .def_property_readonly("contact_time", &Simulation::contact_time)
      .def_property_readonly("stable_time_step", &Simulation::stable_time_step)
      .def_property_readonly("grains", [](py::object self) -> Grains& { return self.cast<Simulation&>().grains(); },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("options", [](const Simulation& s) { return s.options(); })  // a copy
      .def_property_readonly("pair_count", [](const Simulation& s) { return s.neighbours().pairs(); })
      .def_property_readonly("active_contacts", [](const Simulation& s) { return s.neighbours().active_contacts(); })
      .def_property_readonly("neighbour_builds", [](const Simulation& s) { return s.neighbours().builds(); })
      .def_property_readonly("neighbour_refreshes", [](const Simulation& s) { return s.neighbours().refreshes(); },
                             "Partial rebuilds: the grains that moved more than skin/2 searched again")
      .def_property_readonly("strips", [](const Simulation& s) { return s.neighbours().strips(); })
      .def("overlaps", [](const Simulation& s) {
        const OverlapStats o = s.overlaps();
        py::dict d;
        d["contacts"] = o.contacts;
        d["max_fraction"] = o.max_fraction;
        d["mean_fraction"] = o.mean_fraction;
        d["worst_pair"] = py::make_tuple(o.worst_i, o.worst_j);
        return d;
      }, "The touching pairs' overlaps as fractions of the smaller diameter: {contacts, max_fraction, mean_fraction, "
         "worst_pair}")
      .def_property_readonly("peak_overlap", &Simulation::peak_overlap,
                             "The largest overlap any evaluated contact reached in a step since construction, a "
                             "restore or reset_peak_overlap() [d] (not load re-evaluations; pysed's run() resets it "
                             "at each sample)")
      .def("reset_peak_overlap", &Simulation::reset_peak_overlap)
      .def_property_readonly("sleeping", &Simulation::sleeping_count,
                             "Grains asleep now (0 with sleeping off; fixed grains not counted)")
      .def("kinetic_energy", &Simulation::kinetic_energy)
      .def("potential_energy", &Simulation::potential_energy)
      .def_property_readonly("phase_times", &Simulation::phase_times)
      .def("reset_phase_times", &Simulation::reset_phase_times)
      .def("add_fluid", [](Simulation& s, const fluid::FluidOptions& f) {
        auto term = std::make_shared<fluid::CoupledFluid>(f, s.options().domain.area());
        s.add_force_term(term);
        return term;
      }, py::arg("options"))
      .def("add_horizontal_body_force", [](Simulation& s, double z_min, double acceleration_x) {
        s.add_force_term(std::make_shared<HorizontalBodyForce>(z_min, acceleration_x));
      }, py::arg("z_min"), py::arg("acceleration_x"))
      .def("clear_force_terms", &Simulation::clear_force_terms)
      .def("checkpoint", [](Simulation& s) {
        s.canonicalize();
        py::dict d, h;
        d["time"] = s.time();
        d["steps"] = s.steps();
        d["grains"] = grains_state(s.grains());
        const ContactHistory c = s.contact_history();
#define X(name) h[#name] = copy_of(c.name);
        SED_HISTORY_ARRAYS(X)
#undef X
        d["history"] = h;
        return d;
      }, "The state between two steps (after canonicalize(), so the run continues exactly as a restore would): "
         "{'time', 'steps', 'grains': {array...}, 'history': {array...}}; copies")
      .def("restore", [](Simulation& s, const py::dict& d) {
        const Grains g = grains_from_state(d["grains"].cast<py::dict>());
        ContactHistory c;
        const py::dict h = d["history"].cast<py::dict>();
#define X(name) fill_from(c.name, h, #name);
        SED_HISTORY_ARRAYS(X)
#undef X
        s.restore(g, d["time"].cast<double>(), d["steps"].cast<std::size_t>(), c);
      }, py::arg("state"), "Restores a state from checkpoint() (after the fluid is added; restore the fluid too)");

  checked_class<Scene>(m, "Scene", "Everything a run is built from: the bed, the DEM options, the fluid")
      .def(py::init<>())
      .def_field("preset", &Scene::preset)
      .def_field("size", &Scene::size)
      .def_field("settings", &Scene::settings)
      .def_field("bed", &Scene::bed)
      .def_field("simulation", &Scene::simulation)
      .def_field("with_fluid", &Scene::with_fluid)
      .def_field("fluid", &Scene::fluid)
      .def_field("launch_speed", &Scene::launch_speed)
      .def_field("launch_fraction", &Scene::launch_fraction)
      .def("validate", &Scene::validate);
  m.def("scene_preset", &scene_preset, py::arg("name"), py::arg("shields"), py::arg("size") = "small",
        py::arg("settings") = "paper");
  m.def("scene_preset_names", &scene_preset_names);
  m.def("scene_size_names", &scene_size_names);
  m.def("scene_settings_names", &scene_settings_names);
  m.attr("ACCURATE_STIFFNESS_FACTOR") = ACCURATE_STIFFNESS_FACTOR;
  m.attr("ACCURATE_TIME_STEP_FRACTION") = ACCURATE_TIME_STEP_FRACTION;
  m.attr("ACCURATE_UPDATE_INTERVAL") = ACCURATE_UPDATE_INTERVAL;
  m.attr("FAST_STIFFNESS_FACTOR") = FAST_STIFFNESS_FACTOR;
  m.attr("FAST_TIME_STEP_FRACTION") = FAST_TIME_STEP_FRACTION;
  m.attr("FAST_UPDATE_INTERVAL") = FAST_UPDATE_INTERVAL;
  m.attr("FAST_PAPER_LENGTH_X") = FAST_PAPER_LENGTH_X;
  m.attr("FAST_PAPER_BED_THICKNESS") = FAST_PAPER_BED_THICKNESS;
  m.attr("FAST_SLEEP") = FAST_SLEEP;
  m.def("build_run", [](const Scene& scene, std::optional<Bed> bed) {
    SceneRun run;
    {
      py::gil_scoped_release release;
      run = bed ? build_run(scene, *bed) : build_run(scene);
    }
    return py::make_tuple(std::move(run.bed), std::move(run.simulation), run.fluid, run.soft_contact_warning);
  }, py::arg("scene"), py::arg("bed") = py::none(),
     "Prepares the bed (unless given) and builds the simulation and its fluid: (bed, simulation, fluid or None, "
     "soft-contact warning or '')");
  py::class_<ImpactEstimate>(m, "ImpactEstimate",
                             "The impacts a scene's contacts must absorb, as the undamped head-on overlap of two mean "
                             "grains: typical (3 u*, refused at the stop) and fastest of a long run (10 u*, warned)")
      .def_readonly("ustar", &ImpactEstimate::ustar, "u* [sqrt(g d)]")
      .def_readonly("typical_speed", &ImpactEstimate::typical_speed, "3 u* [sqrt(g d)]")
      .def_readonly("typical_overlap", &ImpactEstimate::typical_overlap, "[d]")
      .def_readonly("fastest_speed", &ImpactEstimate::fastest_speed, "10 u* [sqrt(g d)]")
      .def_readonly("fastest_overlap", &ImpactEstimate::fastest_overlap, "[d]")
      .def_readonly("stop", &ImpactEstimate::stop, "simulation.max_overlap_fraction [fraction of the smaller diameter]")
      .def_readonly("stiffness_field", &ImpactEstimate::stiffness_field, "the option that stiffens the contact law")
      .def_readonly("stiffness", &ImpactEstimate::stiffness, "its value")
      .def_readonly("overlap_exponent", &ImpactEstimate::overlap_exponent,
                    "the stiffness goes as overlap^-overlap_exponent")
      .def("stiffness_for_fastest", &ImpactEstimate::stiffness_for_fastest, py::arg("target"),
           "the stiffness option's value for which the fastest impacts overlap target [d]")
      .def("__repr__", [](const ImpactEstimate& e) {
        std::ostringstream o;
        o << "ImpactEstimate(ustar=" << e.ustar << ", typical_overlap=" << e.typical_overlap
          << ", fastest_overlap=" << e.fastest_overlap << ", stop=" << e.stop << ", " << e.stiffness_field << "="
          << e.stiffness << ")";
        return o.str();
      });
  m.def("estimate_impacts", py::overload_cast<const Scene&>(&estimate_impacts), py::arg("scene"),
        "The impact estimate of a scene as it will run (see ImpactEstimate)");
  m.attr("TYPICAL_IMPACT_FACTOR") = TYPICAL_IMPACT_FACTOR;
  m.attr("FASTEST_IMPACT_FACTOR") = FASTEST_IMPACT_FACTOR;

  m.def("contact_names", &contact::names, "Names of the registered contact laws");
  m.def("drag_names", &drag::names, "Names of the registered drag laws");
  m.def("closure_names", &fluid::closure_names, "Names of the registered mixing-length closures");
  m.def("calibrate_r_c", &fluid::calibrate_r_c, py::arg("gamma"), py::arg("kappa") = 0.4, py::arg("intercept") = 5.2);
  m.def("clear_water_profile", [](const std::vector<double>& z_plus, const std::string& closure, double kappa,
                                  double gamma, double r_c, double rtol) {
    fluid::ColumnOptions o;
    o.closure.closure = closure;
    o.closure.kappa = kappa;
    o.closure.gamma = gamma;
    o.closure.r_c = r_c;
    o.rtol = rtol;
    return fluid::solve_steady_column(o, [](double) { return 1.0; }, z_plus).u;
  }, py::arg("z_plus"), py::arg("closure"), py::arg("kappa"), py::arg("gamma"), py::arg("r_c"), py::arg("rtol"),
     "u+ at the heights z+ of a clear fluid over a smooth wall (wall units)");
  m.def("terminal_velocity", [](const std::string& law, double d, double s, double R) {
    drag::DragOptions o;
    o.law = law;
    drag::FluidDrag term(o, s, R);
    return drag::terminal_velocity(term.drag(), d, s);
  }, py::arg("law"), py::arg("diameter"), py::arg("density_ratio"), py::arg("galileo_number"),
     "Settling velocity [sqrt(g d)] of a grain in fluid at rest, from the law's force balance");
  m.def("terminal_velocity", [](const drag::DragOptions& options, double d, double s, double R) {
    options.validate();
    // A lone grain in fluid at rest: phi = 0, where the hindrance factor (1 - phi)^-n is 1 (the
    // force term FluidDrag refuses an exponent, having no phi(z) to apply it with).
    drag::DragOptions lone = options;
    lone.hindrance_exponent = 0.0;
    drag::FluidDrag term(lone, s, R);
    return drag::terminal_velocity(term.drag(), d, s);
  }, py::arg("options"), py::arg("diameter"), py::arg("density_ratio"), py::arg("galileo_number"),
     "Settling velocity [sqrt(g d)] of a lone grain in fluid at rest, from the force balance of the law "
     "and constants of these drag options (a hindrance exponent has no effect there: phi = 0)");
  m.def("grain_size_distribution_names", &grain_size_distribution_names);
  m.def("top_boundary_names", &top_boundary_names);
  m.def("bottom_boundary_names", &bottom_boundary_names);
  m.def("binary_contact_time", &contact::binary_contact_time, py::arg("options"), py::arg("d_i"), py::arg("d_j"),
        py::arg("fixed_partner") = false);
  m.def("stability_time_step", &contact::stability_time_step, py::arg("options"), py::arg("d_min"));
  m.def("prepare_bed", &prepare_bed, py::arg("options"), py::call_guard<py::gil_scoped_release>());
  m.def("measure_bed", &measure_bed, py::arg("bed"));
  m.def("volume_fraction_profile", &volume_fraction_profile, py::arg("grains"), py::arg("domain"), py::arg("dz"),
        py::arg("z_max"));
  m.def("save_bed", &io::save_bed, py::arg("path"), py::arg("bed"));
  m.def("load_bed", &io::load_bed, py::arg("path"));
}
