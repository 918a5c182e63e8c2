#include "libsed/fluid/steady_column.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cmath>
#include <memory>
#include <sstream>

#include "libsed/compat.hpp"
#include "libsed/error.hpp"

namespace sed::fluid {

namespace {

enum class Kind { duran, algebraic };  // duran: its own length equation; algebraic: the registry

struct RhsData {
  const ColumnOptions* o;
  const std::function<double(double)>* tau;
  Kind kind;
  double ustar, r_c;
  std::string error;  // set when the callback fails; the caller rethrows it after CVode returns
};

double mixing_length(const RhsData& d, double zeta, const double* y) {
  const ClosureOptions& c = d.o->closure;
  switch (d.kind) {
    case Kind::duran: return std::exp(y[1]);  // the state is ln l (see solve_steady_column)
    default: return algebraic_mixing_length(c, zeta, d.ustar, d.o->nu);
  }
  return 0.0;
}

// Never lets an exception cross into SUNDIALS: 0 = ok, -1 = unrecoverable (message kept).
int rhs(sunrealtype z, N_Vector y, N_Vector ydot, void* user) {
  auto* d = static_cast<RhsData*>(user);
  try {
    const double* Y = N_VGetArrayPointer(y);
    double* D = N_VGetArrayPointer(ydot);
    const double t = (*d->tau)(z) / d->o->rho;
    if (!std::isfinite(t)) {
      std::ostringstream m;
      m << "the fluid shear stress at z = " << z << " is " << t * d->o->rho << ": must be finite";
      d->error = m.str();
      return -1;
    }
    const double zeta = z - d->o->z_wall;
    D[0] = shear_rate(t, mixing_length(*d, zeta, Y), d->o->nu);
    if (d->kind == Kind::duran) {
      const ClosureOptions& c = d->o->closure;
      const double l = std::exp(Y[1]);
      const double x = Y[0] * l / (d->o->nu * d->r_c);
      // Eq. 11 for ln l: d(ln l)/dz = kappa [1 - exp(-x^gamma)] / l, with -expm1 (no underflow to 0).
      D[1] = -c.kappa * std::expm1(-std::pow(x > 0.0 ? x : 0.0, c.gamma)) / l;
    }
    return 0;
  } catch (const std::exception& e) {
    d->error = e.what();
    return -1;
  } catch (...) {
    d->error = "unknown error in the column right-hand side";
    return -1;
  }
}

std::string sentence(int flag) {
  switch (flag) {
    case CV_TOO_MUCH_WORK: return "CVODE took more internal steps than max_steps allows before the next height";
    case CV_TOO_MUCH_ACC: return "CVODE could not reach the requested accuracy (tolerances too tight)";
    case CV_ERR_FAILURE: return "CVODE's error test failed repeatedly (the profile is too abrupt for the tolerances)";
    case CV_CONV_FAILURE: return "CVODE's Newton iteration failed to converge repeatedly";
    case CV_RHSFUNC_FAIL: return "the column's right-hand side failed";
    default: break;
  }
  return std::string("CVODE failed: ") + CVodeGetReturnFlagName(flag);
}

struct CvodeDeleter {
  void operator()(void* p) const { CVodeFree(&p); }
};

}  // namespace

void ColumnOptions::validate() const {
  closure.validate();
  check_positive("column.rho", rho);
  check_positive("column.nu", nu);
  check_finite("column.z_wall", z_wall);
  check_positive("column.z_start", z_start);
  check_range("column.rtol", rtol, 1e-14, 1e-2, true, true);
  check_range("column.atol", atol, 0.0, 1.0, false, true);
  check_range("column.max_steps", static_cast<double>(max_steps), 10.0, 1e9, true, true);
}

ColumnProfile solve_steady_column(const ColumnOptions& o, const std::function<double(double)>& tau,
                                  const std::vector<double>& z) {
  o.validate();
  const double z0 = o.z_wall + o.z_start;
  for (std::size_t k = 0; k < z.size(); ++k) {
    check_range("z[" + std::to_string(k) + "]", z[k], k ? z[k - 1] : z0, INFINITY, false, false,
                "heights must increase and lie above z_wall + z_start");
  }
  RhsData d{&o, &tau, Kind::algebraic, 0.0, 0.0, {}};
  const std::string& name = o.closure.closure;
  d.kind = name == "duran" ? Kind::duran : Kind::algebraic;
  const double t_wall = tau(o.z_wall) / o.rho;
  check_finite("tau(z_wall)", t_wall * o.rho);
  d.ustar = std::sqrt(std::fabs(t_wall));
  if (d.kind == Kind::duran) d.r_c = o.closure.effective_r_c();

  sundials::Context ctx;
  const int n = d.kind == Kind::duran ? 2 : 1;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, void (*)(N_Vector)> y(N_VNew_Serial(n, ctx), N_VDestroy);
  double* Y = N_VGetArrayPointer(y.get());
  // The asymptotic start (see the header).
  const double t0 = tau(z0) / o.rho;
  Y[0] = t0 * o.z_start / o.nu;
  if (d.kind == Kind::duran && !(std::fabs(t0) > 0.0))
    throw sed::ParameterError("steady fluid column: the shear stress at the start z = " + detail::format_value(z0) +
                              " is 0, so the duran closure has no asymptotic start there; start higher");
  if (d.kind == Kind::duran) {
    const double g = o.closure.gamma, p = (1.0 + g) / (1.0 - g);
    const double a = std::pow(o.closure.kappa / (p * std::pow(d.r_c, g)), 1.0 / (1.0 - g));
    const double us = std::sqrt(std::fabs(t0));
    const double zeta_plus = o.z_start * us / o.nu;
    // The state is ln l: l spans tens of decades between the start and the log layer (l ~ zeta^7
    // for gamma = 3/4), which an absolute tolerance on l itself would not resolve.
    Y[1] = std::log(a) + p * std::log(zeta_plus) + std::log(o.nu / (us > 0.0 ? us : 1.0));
  }
  std::unique_ptr<void, CvodeDeleter> mem(CVodeCreate(CV_BDF, ctx));
  if (!mem) throw SolverError("CVODE: could not create the integrator");
  auto check = [&](int flag, const char* what) {
    if (flag < 0) throw SolverError(std::string("CVODE: ") + what + " failed: " + CVodeGetReturnFlagName(flag));
  };
  sundials::silence(mem.get(), ctx);
  check(CVodeInit(mem.get(), rhs, z0, y.get()), "initialisation");
  check(CVodeSStolerances(mem.get(), o.rtol, o.atol), "setting tolerances");
  check(CVodeSetUserData(mem.get(), &d), "setting user data");
  check(CVodeSetMaxNumSteps(mem.get(), o.max_steps), "setting max_steps");
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, void (*)(SUNMatrix)> A(SUNDenseMatrix(n, n, ctx), SUNMatDestroy);
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, int (*)(SUNLinearSolver)> LS(
      SUNLinSol_Dense(y.get(), A.get(), ctx), SUNLinSolFree);
  check(CVodeSetLinearSolver(mem.get(), LS.get(), A.get()), "attaching the linear solver");

  ColumnProfile out;
  out.z = z;
  sunrealtype t = z0;
  for (double zk : z) {
    const int flag = CVode(mem.get(), zk, y.get(), &t, CV_NORMAL);
    if (flag < 0) {
      std::ostringstream m;
      m << "steady fluid column: " << sentence(flag) << " at z = " << t << " (integrating to z = " << zk << ")";
      if (!d.error.empty()) m << ": " << d.error;
      throw SolverError(m.str());
    }
    const double l = mixing_length(d, zk - o.z_wall, Y);
    out.u.push_back(Y[0]);
    out.l.push_back(l);
    out.dudz.push_back(shear_rate(tau(zk) / o.rho, l, o.nu));
  }
  return out;
}

}  // namespace sed::fluid

namespace sed::fluid {

namespace {

struct CoupledData {
  const ColumnOptions* o;
  const LinearisedDrag* drag;
  Kind kind;
  double r_c;
  std::string error;
};

// State: u, tau, [ln l].
int coupled_rhs(sunrealtype z, N_Vector y, N_Vector ydot, void* user) {
  auto* d = static_cast<CoupledData*>(user);
  try {
    const double* Y = N_VGetArrayPointer(y);
    double* D = N_VGetArrayPointer(ydot);
    const ColumnOptions& o = *d->o;
    const double zeta = z - o.z_wall;
    const double t = Y[1] / o.rho;
    const double l = d->kind == Kind::duran ? std::exp(Y[2])
                                             : algebraic_mixing_length(o.closure, zeta, std::sqrt(std::fabs(t)), o.nu);
    const double K = d->drag->conductance(z), up = d->drag->grain_velocity(z);
    if (!std::isfinite(K) || K < 0.0 || !std::isfinite(up)) {
      d->error = "the drag conductance or grain velocity at z = " + detail::format_value(z) + " is not finite";
      return -1;
    }
    D[0] = shear_rate(t, l, o.nu);
    D[1] = K * (Y[0] - up);
    if (d->kind == Kind::duran) {
      const double x = Y[0] * l / (o.nu * d->r_c);
      D[2] = -o.closure.kappa * std::expm1(-std::pow(x > 0.0 ? x : 0.0, o.closure.gamma)) / l;
    }
    return 0;
  } catch (const std::exception& e) {
    d->error = e.what();
    return -1;
  } catch (...) {
    d->error = "unknown error in the coupled column right-hand side";
    return -1;
  }
}

// Integrates from the start with stress tau0 to the heights `stops` (increasing, last = z_top).
// Returns false (with the state at failure) if CVODE fails; records states at the stops.
bool shoot(CoupledData& d, double tau0, const std::vector<double>& stops, std::vector<std::vector<double>>& states,
           std::string& failure) {
  const ColumnOptions& o = *d.o;
  const double z0 = o.z_wall + o.z_start;
  const int n = d.kind == Kind::duran ? 3 : 2;
  sundials::Context ctx;
  std::unique_ptr<std::remove_pointer_t<N_Vector>, void (*)(N_Vector)> y(N_VNew_Serial(n, ctx), N_VDestroy);
  double* Y = N_VGetArrayPointer(y.get());
  Y[0] = tau0 / o.rho * o.z_start / o.nu;
  Y[1] = tau0;
  if (d.kind == Kind::duran) {
    const double g = o.closure.gamma, p = (1.0 + g) / (1.0 - g);
    const double a = std::pow(o.closure.kappa / (p * std::pow(d.r_c, g)), 1.0 / (1.0 - g));
    const double us = std::sqrt(tau0 / o.rho);
    Y[2] = std::log(a) + p * std::log(o.z_start * us / o.nu) + std::log(o.nu / us);
  }
  std::unique_ptr<void, CvodeDeleter> mem(CVodeCreate(CV_BDF, ctx));
  sundials::silence(mem.get(), ctx);
  // Relative accuracy everywhere: the state spans many decades under a bed.
  if (CVodeInit(mem.get(), coupled_rhs, z0, y.get()) < 0 || CVodeSStolerances(mem.get(), o.rtol, 1e-300) < 0 ||
      CVodeSetUserData(mem.get(), &d) < 0 || CVodeSetMaxNumSteps(mem.get(), o.max_steps) < 0)
    throw SolverError("CVODE: could not set up the coupled column");
  std::unique_ptr<std::remove_pointer_t<SUNMatrix>, void (*)(SUNMatrix)> A(SUNDenseMatrix(n, n, ctx), SUNMatDestroy);
  std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, int (*)(SUNLinearSolver)> LS(
      SUNLinSol_Dense(y.get(), A.get(), ctx), SUNLinSolFree);
  if (CVodeSetLinearSolver(mem.get(), LS.get(), A.get()) < 0) throw SolverError("CVODE: no linear solver");
  states.clear();
  sunrealtype t = z0;
  for (double zk : stops) {
    const int flag = CVode(mem.get(), zk, y.get(), &t, CV_NORMAL);
    if (flag < 0) {
      std::ostringstream m;
      m << sentence(flag) << " at z = " << t;
      if (!d.error.empty()) m << ": " << d.error;
      failure = m.str();
      return false;
    }
    states.emplace_back(Y, Y + n);
  }
  return true;
}

}  // namespace

CoupledColumnProfile solve_coupled_column(const ColumnOptions& o, const LinearisedDrag& drag, double rho_ustar2,
                                          double z_top, const std::vector<double>& z) {
  o.validate();
  check_positive("rho_f u*^2", rho_ustar2, "m g/d^2");
  const double z0 = o.z_wall + o.z_start;
  check_range("z_top", z_top, z0, INFINITY, false, false, "d");
  for (std::size_t k = 0; k < z.size(); ++k)
    check_range("z[" + std::to_string(k) + "]", z[k], k ? z[k - 1] : z0, z_top, false, true,
                "heights must increase and lie in (z_wall + z_start, z_top]");
  if (!drag.conductance || !drag.grain_velocity) throw ParameterError("drag: conductance and grain_velocity needed");
  CoupledData d{&o, &drag, Kind::algebraic, 0.0, {}};
  const std::string& name = o.closure.closure;
  d.kind = name == "duran" ? Kind::duran : Kind::algebraic;
  if (d.kind == Kind::duran) d.r_c = o.closure.effective_r_c();

  std::vector<double> stops = z;
  if (stops.empty() || stops.back() < z_top) stops.push_back(z_top);
  std::vector<std::vector<double>> states;
  std::string failure;
  // Bisection on ln(tau0). tau(z_top) grows with tau0; deep under a bed the stress is smaller
  // than at the top by a factor that can reach e^-100 and more, so the bracket is found by steps
  // of e^-10 downward from rho u*^2.
  // A shot that fails on the way has blown up along the growing mode: its start stress is too
  // large (the bisection treats it as an overshoot).
  bool last_ok = false;
  auto top_stress = [&](double ln_tau0) {
    last_ok = shoot(d, std::exp(ln_tau0), stops, states, failure);
    return last_ok ? states.back()[1] : INFINITY;
  };
  double hi = std::log(rho_ustar2);
  const double top_hi = top_stress(hi);
  if (top_hi < rho_ustar2 * (1.0 - 1e-12))
    throw SolverError("coupled fluid column: even a start stress of rho u*^2 leaves tau(z_top) = " +
                      detail::format_value(top_hi) + " below rho u*^2 = " + detail::format_value(rho_ustar2) +
                      ": the grains drive the fluid faster than the imposed stress");
  double lo = hi;
  if (top_hi > rho_ustar2 * (1.0 + 1e-12)) {
    int k = 0;
    do {
      hi = lo;
      lo -= 10.0;
      if (++k > 70) throw SolverError("coupled fluid column: no start stress above e^-700 rho u*^2 fits");
    } while (top_stress(lo) >= rho_ustar2);
    for (int it = 0; it < 200 && hi - lo > 1e-14 * std::fabs(hi) + 1e-14; ++it) {
      const double mid = 0.5 * (lo + hi);
      (top_stress(mid) < rho_ustar2 ? lo : hi) = mid;
    }
  }
  top_stress(lo);  // leaves the states of the solution
  if (!last_ok) throw SolverError("coupled fluid column: " + failure);
  CoupledColumnProfile out;
  out.tau_start = std::exp(lo);
  out.z = z;
  for (std::size_t k = 0; k < z.size(); ++k) {
    const auto& s = states[k];
    const double zeta = z[k] - o.z_wall, t = s[1] / o.rho;
    const double l = d.kind == Kind::duran ? std::exp(s[2])
                                           : algebraic_mixing_length(o.closure, zeta, std::sqrt(std::fabs(t)), o.nu);
    out.u.push_back(s[0]);
    out.tau.push_back(s[1]);
    out.l.push_back(l);
    out.dudz.push_back(shear_rate(t, l, o.nu));
  }
  return out;
}

}  // namespace sed::fluid
