// Side-by-side benchmark: eomgen's generated code (the static library built
// from crate/, C interface below) against Pinocchio's ABA, CRBA and RNEA on
// the same models and the same random states, and eomgen's generated
// forward-dynamics derivatives against Pinocchio's computeABADerivatives.
// Built and run by run.sh.
//
// For every model: build the Pinocchio model from the description that the
// crate's build.rs wrote from the same model file, draw random states in
// eomgen's layout, convert them to Pinocchio's, check on a few states that
// both sides agree (forward dynamics, mass matrix, inverse dynamics, the
// derivatives of forward dynamics), then
// time both, interleaved, best of the repetitions. Prints one JSON object per
// model on stdout (run.sh turns them into a table). Exit status 1 if any
// model disagrees.
//
// Usage: bench [--states N] [--reps R] [--min-ms T] [--wall] [--callgrind] [--tol X] [--tol-derivatives X]
//              [--only NAME,...]
//              [--perturb REL]   (Pinocchio's masses times 1 + REL: every model must then disagree)

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <valgrind/callgrind.h>

#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
size_t eom_model_count();
const char *eom_model_name(size_t i);
const char *eom_model_pinocchio(size_t i);
bool eom_model_dims(size_t i, size_t *dims);
void eom_eval(size_t i, const double *q, const double *v, const double *u, const double *a, double *vdot,
              double *mass, double *id, double *generalized_forces);
void eom_eval_derivatives(size_t i, const double *q, const double *v, const double *u, double *dq, double *dv,
                          double *du);
double eom_run(size_t i, unsigned f, const double *q, const double *v, const double *u, const double *a, size_t n,
               size_t loops, double (*clock)());
}

using Eigen::Index;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

struct Options {
  size_t states = 256;
  int reps = 7;
  double min_ms = 40.0;
  bool wall = false;
  double perturb = 0.0;  // relative change of every Pinocchio body mass (proves the check)
  bool callgrind = false;
  double tol = 1e-9;
  double tol_derivatives = 1e-8;
  std::vector<std::string> only;
};

// ---------------------------------------------------------------- model

static Matrix3d read_matrix(std::istringstream &in) {
  Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) in >> m(r, c);
  return m;
}

static Vector3d read_vector(std::istringstream &in) {
  Vector3d v;
  in >> v[0] >> v[1] >> v[2];
  return v;
}

// Pinocchio's dedicated joint for an axis along +x, +y or +z (as its URDF
// parser chooses), else the unaligned one.
template <class X, class Y, class Z, class Unaligned>
static pinocchio::JointModel axis_joint(const Vector3d &axis) {
  if (axis == Vector3d::UnitX()) return X();
  if (axis == Vector3d::UnitY()) return Y();
  if (axis == Vector3d::UnitZ()) return Z();
  return Unaligned(axis);
}

static pinocchio::JointModel joint_model(const std::string &kind, const Vector3d &axis) {
  using namespace pinocchio;
  if (kind == "free") return JointModelFreeFlyer();
  if (kind == "spherical") return JointModelSpherical();
  if (kind == "revolute")
    return axis_joint<JointModelRX, JointModelRY, JointModelRZ, JointModelRevoluteUnaligned>(axis);
  if (kind == "prismatic")
    return axis_joint<JointModelPX, JointModelPY, JointModelPZ, JointModelPrismaticUnaligned>(axis);
  throw std::runtime_error("unknown joint kind `" + kind + "`");
}

// The description's format is documented in crate/build.rs.
static pinocchio::Model build_model(const std::string &name, const std::string &text, double perturb) {
  pinocchio::Model model;
  model.name = name;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "gravity") {
      model.gravity.linear(read_vector(in));
      model.gravity.angular().setZero();
    } else if (tag == "joint") {
      std::string kind;
      size_t parent;
      in >> kind >> parent;
      Vector3d axis = read_vector(in);
      Matrix3d r = read_matrix(in);
      Vector3d p = read_vector(in);
      model.addJoint(parent, joint_model(kind, axis), pinocchio::SE3(r, p),
                     "j" + std::to_string(model.njoints));
    } else if (tag == "body") {
      size_t joint;
      double mass;
      in >> joint >> mass;
      mass *= 1.0 + perturb;
      Vector3d com = read_vector(in);
      Matrix3d inertia = read_matrix(in);
      model.appendBodyToJoint(joint, pinocchio::Inertia(mass, com, inertia), pinocchio::SE3::Identity());
    } else if (!tag.empty()) {
      throw std::runtime_error("bad description line: " + line);
    }
    if (in.fail()) throw std::runtime_error("bad description line: " + line);
  }
  return model;
}

// ---------------------------------------------------------------- layouts

// One state: eomgen's layout (docs/model-format.md) and Pinocchio's.
// They differ only at a free joint: eomgen's linear velocity is the origin's
// velocity in the parent frame, Pinocchio's the same in the child frame
// (v_pin = R^T v_eom). So v_pin = T v_eom with T block-diagonal, generalized
// forces tau_pin = T^-T Q_eom, M_eom = T^T M_pin T, and for accelerations
// a_pin_lin = R^T a_eom_lin - w x v_pin_lin.
struct State {
  VectorXd q, v, u, a;              // eomgen: q, v, inputs, an acceleration for ID
  VectorXd v_pin, a_pin;            // Pinocchio's v and a
  VectorXd tau_pin;                 // Pinocchio's tau = T^-T Q_eom(q, v, u)
  MatrixXd t;                       // T (nv x nv)
};

static std::vector<Index> free_joints(const pinocchio::Model &model) {
  std::vector<Index> out;
  for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j)
    if (model.joints[j].shortname() == "JointModelFreeFlyer") out.push_back(j);
  return out;
}

static Matrix3d quat_rotation(const VectorXd &q, Index at) {
  Eigen::Quaterniond quat(q[at + 3], q[at], q[at + 1], q[at + 2]);  // w, x, y, z
  return quat.toRotationMatrix();
}

static MatrixXd velocity_map(const pinocchio::Model &model, const VectorXd &q) {
  MatrixXd t = MatrixXd::Identity(model.nv, model.nv);
  for (Index j : free_joints(model)) {
    Index iq = model.joints[j].idx_q(), iv = model.joints[j].idx_v();
    t.block<3, 3>(iv, iv) = quat_rotation(q, iq + 3).transpose();
  }
  return t;
}

// Pinocchio's acceleration from eomgen's (`to_pin`) or back.
static VectorXd convert_acceleration(const pinocchio::Model &model, const State &s, const VectorXd &a, bool to_pin) {
  VectorXd out = a;
  for (Index j : free_joints(model)) {
    Index iq = model.joints[j].idx_q(), iv = model.joints[j].idx_v();
    Matrix3d r = quat_rotation(s.q, iq + 3);
    Vector3d w = s.v.segment<3>(iv + 3);
    Vector3d v_pin = s.v_pin.segment<3>(iv);
    if (to_pin)
      out.segment<3>(iv) = r.transpose() * a.segment<3>(iv) - w.cross(v_pin);
    else
      out.segment<3>(iv) = r * (a.segment<3>(iv) + w.cross(v_pin));
  }
  return out;
}

// Coordinates uniform in [-pi, pi]; quaternions uniform on the unit sphere.
static VectorXd random_q(const pinocchio::Model &model, std::mt19937_64 &rng) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::normal_distribution<double> normal;
  VectorXd q(model.nq);
  for (Index k = 0; k < model.nq; ++k) q[k] = angle(rng);
  for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j) {
    std::string kind = model.joints[j].shortname();
    Index iq = model.joints[j].idx_q();
    if (kind != "JointModelFreeFlyer" && kind != "JointModelSpherical") continue;
    Eigen::Vector4d quat(normal(rng), normal(rng), normal(rng), normal(rng));
    q.segment<4>(kind == "JointModelFreeFlyer" ? iq + 3 : iq) = quat.normalized();
  }
  return q;
}

static std::vector<State> random_states(size_t model, const pinocchio::Model &pm, size_t n, size_t nu) {
  std::mt19937_64 rng(20261214 + model);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto vec = [&](Index len) {
    VectorXd x(len);
    for (Index k = 0; k < len; ++k) x[k] = unit(rng);
    return x;
  };
  std::vector<State> out(n);
  VectorXd vdot(pm.nv), id(pm.nv), q_gen(pm.nv);
  MatrixXd mass(pm.nv, pm.nv);
  for (State &s : out) {
    s.q = random_q(pm, rng);
    s.v = vec(pm.nv);
    s.u = vec((Index)nu);
    s.a = vec(pm.nv);
    s.t = velocity_map(pm, s.q);
    s.v_pin = s.t * s.v;
    s.a_pin = convert_acceleration(pm, s, s.a, true);
    eom_eval(model, s.q.data(), s.v.data(), s.u.data(), s.a.data(), vdot.data(), mass.data(), id.data(),
             q_gen.data());
    s.tau_pin = s.t.transpose().inverse() * q_gen;
  }
  return out;
}

// ---------------------------------------------------------------- derivatives

// eomgen's chart of the tangent state (docs/model-format.md, "Linearization"):
// revolute and prismatic coordinates and a free joint's position (in the
// parent frame) move by dq~, a quaternion q0 becomes q0 * exp(dtheta / 2)
// (rotation vector dtheta in the child frame).
static VectorXd retract(const pinocchio::Model &pm, const VectorXd &q, const VectorXd &dq) {
  VectorXd out = q;
  for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)pm.njoints; ++j) {
    std::string kind = pm.joints[j].shortname();
    Index iq = pm.joints[j].idx_q(), iv = pm.joints[j].idx_v(), quat_q = iq, quat_v = iv;
    if (kind == "JointModelFreeFlyer") {
      out.segment<3>(iq) += dq.segment<3>(iv);
      quat_q += 3;
      quat_v += 3;
    } else if (kind != "JointModelSpherical") {
      out[iq] += dq[iv];  // revolute, prismatic: one coordinate
      continue;
    }
    Eigen::Quaterniond q0(q[quat_q + 3], q[quat_q], q[quat_q + 1], q[quat_q + 2]);
    Vector3d t = dq.segment<3>(quat_v);
    Eigen::Quaterniond d = Eigen::Quaterniond::Identity();
    if (t.norm() > 0) d = Eigen::Quaterniond(Eigen::AngleAxisd(t.norm(), t / t.norm()));
    Eigen::Quaterniond r = q0 * d;
    out.segment<4>(quat_q) << r.x(), r.y(), r.z(), r.w();
  }
  return out;
}

// d/dt at t = 0 of eomgen's generalized forces Q(q (+) t dq, v + t dv, u + t du)
// (springs, dampers, loads and inputs: Pinocchio's derivatives hold tau
// fixed), by the fourth-order central difference of step 1e-3 (error about
// 1e-12 relative for these smooth forces; exact for the linear ones).
static VectorXd force_derivative(size_t model, const pinocchio::Model &pm, const State &s, const VectorXd &dq,
                                 const VectorXd &dv, const VectorXd &du) {
  const double h = 1e-3;
  VectorXd vdot(pm.nv), id(pm.nv), q_gen(pm.nv), zero = VectorXd::Zero(pm.nv);
  MatrixXd mass(pm.nv, pm.nv);
  auto q_at = [&](double t) {
    VectorXd q = retract(pm, s.q, t * dq), v = s.v + t * dv, u = s.u + t * du;
    eom_eval(model, q.data(), v.data(), u.data(), zero.data(), vdot.data(), mass.data(), id.data(), q_gen.data());
    return VectorXd(q_gen);
  };
  return (8.0 * (q_at(h) - q_at(-h)) - (q_at(2 * h) - q_at(-2 * h))) / (12.0 * h);
}

// The derivatives of eomgen's forward dynamics in its own tangent chart.
struct Derivatives {
  MatrixXd dq, dv, du;  // d vdot / d q~, d vdot / d v, d vdot / d u
};

// eomgen's derivatives from Pinocchio's computeABADerivatives (ddq_dq,
// ddq_dv, Minv), one column per eomgen tangent direction (dq~, dv, du):
// Pinocchio's inputs move by dq_pin = T dq~ (its free-flyer tangent is local:
// dp = R drho), dv_pin = T dv + [v_pin_lin]x dtheta, dtau = T dQ +
// [tau_lin]x dtheta (d(R^T x) = (R^T x) x dtheta), with dQ of eomgen's Q by
// force_derivative; then da_pin = ddq_dq dq_pin + ddq_dv dv_pin + Minv dtau,
// and eomgen's linear acceleration R (a_lin + w x v_pin_lin) is
// differentiated by the product rule. Without free joints T = 1 and this is
// ddq_dq + Minv dQ/dq~ (and likewise for v, u).
static Derivatives pinocchio_derivatives(size_t model, const pinocchio::Model &pm, pinocchio::Data &data,
                                         const State &s) {
  const Index nv = pm.nv, nu = s.u.size();
  VectorXd a = pinocchio::aba(pm, data, s.q, s.v_pin, s.tau_pin);
  pinocchio::computeABADerivatives(pm, data, s.q, s.v_pin, s.tau_pin);
  MatrixXd minv = data.Minv.triangularView<Eigen::Upper>();
  minv.triangularView<Eigen::StrictlyLower>() = minv.transpose();
  MatrixXd ddq_dq = data.ddq_dq, ddq_dv = data.ddq_dv;
  auto column = [&](const VectorXd &dq, const VectorXd &dv, const VectorXd &du) {
    VectorXd dv_pin = s.t * dv, dtau = s.t * force_derivative(model, pm, s, dq, dv, du);
    for (Index j : free_joints(pm)) {
      Index iv = pm.joints[j].idx_v();
      Vector3d theta = dq.segment<3>(iv + 3);
      dv_pin.segment<3>(iv) += s.v_pin.segment<3>(iv).cross(theta);
      dtau.segment<3>(iv) += s.tau_pin.segment<3>(iv).cross(theta);
    }
    VectorXd da = ddq_dq * (s.t * dq) + ddq_dv * dv_pin + minv * dtau, out = da;
    for (Index j : free_joints(pm)) {
      Index iq = pm.joints[j].idx_q(), iv = pm.joints[j].idx_v();
      Vector3d theta = dq.segment<3>(iv + 3), w = s.v.segment<3>(iv + 3), dw = dv.segment<3>(iv + 3);
      Vector3d v_lin = s.v_pin.segment<3>(iv), a_lin = a.segment<3>(iv);
      out.segment<3>(iv) = quat_rotation(s.q, iq + 3) *
                           (theta.cross(a_lin + w.cross(v_lin)) + da.segment<3>(iv) + dw.cross(v_lin) +
                            w.cross(dv_pin.segment<3>(iv)));
    }
    return out;
  };
  Derivatives out{MatrixXd(nv, nv), MatrixXd(nv, nv), MatrixXd(nv, nu)};
  VectorXd zero_v = VectorXd::Zero(nv), zero_u = VectorXd::Zero(nu);
  for (Index k = 0; k < nv; ++k) {
    out.dq.col(k) = column(VectorXd::Unit(nv, k), zero_v, zero_u);
    out.dv.col(k) = column(zero_v, VectorXd::Unit(nv, k), zero_u);
  }
  for (Index k = 0; k < nu; ++k) out.du.col(k) = column(zero_v, zero_v, VectorXd::Unit(nu, k));
  return out;
}

// ---------------------------------------------------------------- agreement

// max |x - y| / max(max |y|, scale, 1e-12); NaN when either holds NaN.
static double relative_error(const Eigen::Ref<const MatrixXd> &x, const Eigen::Ref<const MatrixXd> &y,
                             double scale = 0.0) {
  if (x.hasNaN() || y.hasNaN() || std::isnan(scale)) return NAN;
  if (y.size() == 0) return 0.0;
  scale = std::max({y.cwiseAbs().maxCoeff(), scale, 1e-12});
  return (x - y).cwiseAbs().maxCoeff() / scale;
}

struct Agreement {
  double fd = 0, mass = 0, id = 0;
  double dq = 0, dv = 0, du = 0;  // forward-dynamics derivatives
};

// Worst relative errors over the first `count` states; NaN propagates.
static Agreement check(size_t model, const pinocchio::Model &pm, pinocchio::Data &data,
                       const std::vector<State> &states, size_t count) {
  Agreement worst;
  VectorXd vdot(pm.nv), id(pm.nv), q_gen(pm.nv);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> mass(pm.nv, pm.nv);
  auto keep = [](double &slot, double e) { slot = (std::isnan(e) || std::isnan(slot)) ? NAN : std::max(slot, e); };
  for (size_t k = 0; k < std::min(count, states.size()); ++k) {
    const State &s = states[k];
    eom_eval(model, s.q.data(), s.v.data(), s.u.data(), s.a.data(), vdot.data(), mass.data(), id.data(),
             q_gen.data());
    VectorXd fd_pin = pinocchio::aba(pm, data, s.q, s.v_pin, s.tau_pin);
    keep(worst.fd, relative_error(vdot, convert_acceleration(pm, s, fd_pin, false)));
    pinocchio::crba(pm, data, s.q);
    MatrixXd m_pin = data.M.triangularView<Eigen::Upper>();
    m_pin.triangularView<Eigen::StrictlyLower>() = m_pin.transpose();
    keep(worst.mass, relative_error(mass, s.t.transpose() * m_pin * s.t));
    VectorXd id_pin = pinocchio::rnea(pm, data, s.q, s.v_pin, s.a_pin);
    keep(worst.id, relative_error(id, s.t.transpose() * id_pin));
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> dq(pm.nv, pm.nv), dv(pm.nv, pm.nv),
        du(pm.nv, s.u.size());
    eom_eval_derivatives(model, s.q.data(), s.v.data(), s.u.data(), dq.data(), dv.data(), du.data());
    Derivatives pin = pinocchio_derivatives(model, pm, data, s);
    // Each relative to the largest entry of the three (d vdot / d q~ is
    // zero for a free body in free space, and Pinocchio's rounding noise).
    double scale = std::max({pin.dq.cwiseAbs().maxCoeff(), pin.dv.cwiseAbs().maxCoeff(),
                             pin.du.size() ? pin.du.cwiseAbs().maxCoeff() : 0.0});
    keep(worst.dq, relative_error(dq, pin.dq, scale));
    keep(worst.dv, relative_error(dv, pin.dv, scale));
    keep(worst.du, relative_error(du, pin.du, scale));
  }
  return worst;
}

// ---------------------------------------------------------------- timing

// ABA_DERIVATIVES: eomgen's forward_dynamics_derivatives / Pinocchio's computeABADerivatives.
enum Function : unsigned { FD = 0, MASS = 1, ID = 2, ABA_DERIVATIVES = 3 };
static const char *const FUNCTION_NAMES[] = {"fd", "mass", "id", "aba_derivatives"};

// Flat copies of the states for the eomgen side (its loops run in Rust).
struct Flat {
  std::vector<double> q, v, u, a;
  explicit Flat(const std::vector<State> &states) {
    for (const State &s : states) {
      q.insert(q.end(), s.q.data(), s.q.data() + s.q.size());
      v.insert(v.end(), s.v.data(), s.v.data() + s.v.size());
      u.insert(u.end(), s.u.data(), s.u.data() + s.u.size());
      a.insert(a.end(), s.a.data(), s.a.data() + s.a.size());
    }
  }
};

// The clock of both sides: the thread's CPU time (default; it excludes the
// time the thread waits for its core on a shared machine) or, with --wall,
// the monotonic wall clock.
static clockid_t g_clock = CLOCK_THREAD_CPUTIME_ID;

extern "C" double now_ns() {
  timespec ts;
  clock_gettime(g_clock, &ts);
  return double(ts.tv_sec) * 1e9 + double(ts.tv_nsec);
}

// Nanoseconds of `loops` passes of Pinocchio's function `f` over the states.
__attribute__((noinline)) static double pinocchio_run(Function f, const pinocchio::Model &pm, pinocchio::Data &data,
                                                      const std::vector<State> &states, size_t loops) {
  double start = now_ns();
  for (size_t l = 0; l < loops; ++l)
    for (const State &s : states) {
      switch (f) {
        case FD: pinocchio::aba(pm, data, s.q, s.v_pin, s.tau_pin); break;
        case MASS: pinocchio::crba(pm, data, s.q); break;
        case ID: pinocchio::rnea(pm, data, s.q, s.v_pin, s.a_pin); break;
        case ABA_DERIVATIVES: pinocchio::computeABADerivatives(pm, data, s.q, s.v_pin, s.tau_pin); break;
      }
      asm volatile("" : : "r"(data.ddq.data()), "r"(data.M.data()), "r"(data.tau.data()) : "memory");
    }
  return now_ns() - start;
}

__attribute__((noinline)) static double eomgen_run(Function f, size_t model, const Flat &flat, size_t n, size_t loops) {
  return eom_run(model, f, flat.q.data(), flat.v.data(), flat.u.data(), flat.a.data(), n, loops, now_ns);
}

struct Timing {
  double eomgen[4] = {NAN, NAN, NAN, NAN};
  double pinocchio[4] = {NAN, NAN, NAN, NAN};
};

// Loops per repetition so that one takes at least `min_ms` (from a 1-loop probe).
static size_t calibrate(double probe_ns, double min_ms) {
  return std::max<size_t>(1, (size_t)std::ceil(min_ms * 1e6 / std::max(probe_ns, 1.0)));
}

// Best ns per call of each function and side, repetitions interleaved.
static Timing time_model(size_t model, const pinocchio::Model &pm, pinocchio::Data &data,
                         const std::vector<State> &states, const Options &opt) {
  Flat flat(states);
  size_t n = states.size();
  Timing best;
  for (unsigned f = FD; f <= ABA_DERIVATIVES; ++f) {
    size_t pin_loops = calibrate(pinocchio_run(Function(f), pm, data, states, 1), opt.min_ms);
    size_t eom_loops = calibrate(eomgen_run(Function(f), model, flat, n, 1), opt.min_ms);
    for (int r = 0; r < opt.reps; ++r) {
      double p = pinocchio_run(Function(f), pm, data, states, pin_loops) / double(pin_loops * n);
      best.pinocchio[f] = r == 0 ? p : std::min(best.pinocchio[f], p);
      double e = eomgen_run(Function(f), model, flat, n, eom_loops) / double(eom_loops * n);
      best.eomgen[f] = r == 0 ? e : std::min(best.eomgen[f], e);
    }
  }
  return best;
}

// Instructions per call under callgrind (client requests mark each region):
// one pass over the states per function and side, each dumped separately
// with a description `model/function/side` that table.py reads back.
static void callgrind_model(size_t model, const std::string &name, const pinocchio::Model &pm,
                            pinocchio::Data &data, const std::vector<State> &states) {
  Flat flat(states);
  // Named strings: the client request reads the description after the
  // statement that computes it, so a temporary would already be gone.
  for (unsigned f = FD; f <= ABA_DERIVATIVES; ++f) {
    std::string tag = name + "/" + FUNCTION_NAMES[f];
    std::string pin_tag = tag + "/pinocchio", setup_tag = tag + "/eomgen-setup", eom_tag = tag + "/eomgen";
    pinocchio_run(Function(f), pm, data, states, 1);  // warm
    CALLGRIND_ZERO_STATS;
    pinocchio_run(Function(f), pm, data, states, 1);
    CALLGRIND_DUMP_STATS_AT(pin_tag.c_str());
    // The Rust side copies the states into arrays first: a pass of no
    // loops measures that, for table.py to subtract.
    eomgen_run(Function(f), model, flat, states.size(), 1);
    CALLGRIND_ZERO_STATS;
    eomgen_run(Function(f), model, flat, states.size(), 0);
    CALLGRIND_DUMP_STATS_AT(setup_tag.c_str());
    eomgen_run(Function(f), model, flat, states.size(), 1);
    CALLGRIND_DUMP_STATS_AT(eom_tag.c_str());
  }
}

// ---------------------------------------------------------------- main

static Options parse_options(int argc, char **argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--states") opt.states = std::stoul(next());
    else if (a == "--reps") opt.reps = std::stoi(next());
    else if (a == "--min-ms") opt.min_ms = std::stod(next());
    else if (a == "--tol") opt.tol = std::stod(next());
    else if (a == "--tol-derivatives") opt.tol_derivatives = std::stod(next());
    else if (a == "--callgrind") opt.callgrind = true;
    else if (a == "--wall") opt.wall = true;
    else if (a == "--perturb") opt.perturb = std::stod(next());
    else if (a == "--only") {
      std::stringstream list(next());
      for (std::string s; std::getline(list, s, ',');) opt.only.push_back(s);
    } else throw std::runtime_error("unknown option " + a);
  }
  if (opt.states == 0 || opt.reps <= 0) throw std::runtime_error("--states and --reps must be positive");
  if (opt.wall) g_clock = CLOCK_MONOTONIC;
  return opt;
}

static void print_json(const std::string &name, const pinocchio::Model &pm, const Agreement &agree, bool ok,
                       const Timing *t) {
  auto num = [](double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", x);
    return std::isnan(x) ? std::string("NaN") : std::string(buf);
  };
  std::printf("{\"model\": \"%s\", \"nq\": %d, \"nv\": %d, \"agree\": %s, \"err_fd\": %s, \"err_mass\": %s, \"err_id\": %s",
              name.c_str(), pm.nq, pm.nv, ok ? "true" : "false", num(agree.fd).c_str(), num(agree.mass).c_str(),
              num(agree.id).c_str());
  std::printf(", \"err_dq\": %s, \"err_dv\": %s, \"err_du\": %s", num(agree.dq).c_str(), num(agree.dv).c_str(),
              num(agree.du).c_str());
  if (t) {
    for (int f = 0; f < 4; ++f) std::printf(", \"eomgen_%s\": %.1f", FUNCTION_NAMES[f], t->eomgen[f]);
    for (int f = 0; f < 4; ++f) std::printf(", \"pinocchio_%s\": %.1f", FUNCTION_NAMES[f], t->pinocchio[f]);
  }
  std::printf("}\n");
  std::fflush(stdout);
}

int main(int argc, char **argv) try {
  Options opt = parse_options(argc, argv);
  bool all_agree = true;
  for (size_t i = 0; i < eom_model_count(); ++i) {
    std::string name = eom_model_name(i);
    if (!opt.only.empty() && std::find(opt.only.begin(), opt.only.end(), name) == opt.only.end()) continue;
    size_t dims[3];
    eom_model_dims(i, dims);
    pinocchio::Model pm = build_model(name, eom_model_pinocchio(i), opt.perturb);
    if ((size_t)pm.nq != dims[0] || (size_t)pm.nv != dims[1])
      throw std::runtime_error(name + ": Pinocchio model has nq " + std::to_string(pm.nq) + ", nv " +
                               std::to_string(pm.nv) + "; eomgen " + std::to_string(dims[0]) + ", " +
                               std::to_string(dims[1]));
    pinocchio::Data data(pm);
    std::vector<State> states = random_states(i, pm, opt.states, dims[2]);
    Agreement agree = check(i, pm, data, states, 8);
    bool ok = agree.fd <= opt.tol && agree.mass <= opt.tol && agree.id <= opt.tol &&
              agree.dq <= opt.tol_derivatives && agree.dv <= opt.tol_derivatives && agree.du <= opt.tol_derivatives;
    if (!ok) {
      std::fprintf(stderr,
                   "DISAGREEMENT %s: relative error fd %.3g, mass matrix %.3g, inverse dynamics %.3g (tolerance %.0e); "
                   "d vdot / d q~ %.3g, d vdot / d v %.3g, d vdot / d u %.3g (tolerance %.0e)\n",
                   name.c_str(), agree.fd, agree.mass, agree.id, opt.tol, agree.dq, agree.dv, agree.du,
                   opt.tol_derivatives);
      all_agree = false;
      print_json(name, pm, agree, false, nullptr);
      continue;
    }
    if (opt.callgrind) {
      callgrind_model(i, name, pm, data, states);
      print_json(name, pm, agree, true, nullptr);
    } else {
      Timing t = time_model(i, pm, data, states, opt);
      print_json(name, pm, agree, true, &t);
    }
  }
  return all_agree ? 0 : 1;
} catch (const std::exception &e) {
  std::fprintf(stderr, "bench: %s\n", e.what());
  return 2;
}
