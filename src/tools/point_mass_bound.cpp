// Point-mass minimum-time reference of a course: the fastest lap of a point mass with the vehicle's thrust
// limit through every race gate's opening, in order; the lap a quadrotor with that thrust limit cannot beat
// (up to the local optimum and the discretisation, docs/results.md "The point-mass bound").
//
// Flags: usage() below. Without --seeds / --gates-dir: the nominal gates; with them, the true gates of each
// draw, as batch_racer.
// --csv: a row per course and draw: course, kind, seed, file (as batch_racer's table names the draw), thrust,
//   radius, nodes, bound [s], slowest_start (the slowest converged start's lap), top_speed, converged (starts),
//   gap [m], seconds. --trajectory: the last bound's nodes (t, p, v, the interval's thrust, the gate a leg ends
//   at and its crossing in the opening's width and height coordinates). Exit 3 if a draw has no converged start.
// Problem: state p, v; thrust acceleration f with |f| <= T (the vehicle's max thrust / mass, or --thrust);
//   p' = v, v' = f - g z - c |v| v (g, c: the vehicle file's gravity and drag coefficient). Start at rest at the
//   course start. Race gate k (every lap) is passed at a point of its plane inside its opening shrunk by the
//   collision radius (--radius, default the vehicle's collider_radius), moving along its race normal (oriented
//   from the previous gate towards the next, as the planner does); the last gate's plane is taken gate_width
//   before it (the referee counts a pass that far from the plane). Free end velocity; lap = the last pass.
//   No rate, tilt, speed or motor limit, no ground.
// Method (single shooting, as the direct methods of the time-optimal point-mass planners): each leg (start or
//   gate to the next gate) has N intervals of duration T_leg / N; the thrust has norm T (minimum time saturates
//   it: the Hamiltonian has no singular arc) and a constant direction per interval; 4 RK4 steps per interval.
//   Minimise sum T_leg subject to the crossing equalities by sequential quadratic programming (BFGS, an l1
//   merit function); the gradients are forward sensitivities (Ceres' Jets on one interval). Starts: Hermite
//   legs through the gate centres at K cruise speeds, 8 to 20 m/s; the fastest start is reported, checked by
//   integrating its thrust from rest with 16 RK4 steps per interval. A local optimum of the discretised
//   problem: the continuous one is below it by the discretisation error (docs/results.md).
#include <ceres/jet.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>

#include "dynamics/vehicle_params.h"
#include "tool_args.h"

using namespace dr::tools;

[[noreturn]] void dr::tools::usage(const std::string& why) {
  std::cerr << "point_mass_bound: " << why << "\n"
            << "usage: point_mass_bound [--course F | --courses DIR] [--seeds A:B | --seeds a,b,c | --gates-dir DIR]\n"
            << "       [--thrust T] [--radius R] [--nodes N] [--starts K] [--vehicle F] [--data DIR] [--csv F]\n"
            << "       [--trajectory F] [--quiet]\n";
  std::exit(2);
}

namespace {

using Eigen::Vector3d;
using State = std::array<double, 6>;  // p, v

struct Model {
  double thrust, g, c;
};

// A gate opening as the point mass must pass it: centre, unit in-plane axes, race normal, half extents
// (already shrunk by the collision radius).
struct Opening {
  std::string name;
  Vector3d center, width, height, normal;
  double half_w, half_h;
};

template <typename S>
void derivative(const Model& m, const S* x, const S* f, S* dx) {
  using std::sqrt;
  const S speed = sqrt(x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + S(1e-12));
  for (int i = 0; i < 3; ++i) {
    dx[i] = x[3 + i];
    dx[3 + i] = f[i] - m.c * speed * x[3 + i];
  }
  dx[5] -= S(m.g);
}

// x after h seconds of constant thrust acceleration f, `steps` RK4 steps (in place allowed).
template <typename S>
void integrate(const Model& m, const S* x0, const S* f, const S& h, int steps, S* out) {
  S x[6], k[4][6], y[6];
  for (int i = 0; i < 6; ++i) x[i] = x0[i];
  const S dt = h / double(steps);
  for (int s = 0; s < steps; ++s) {
    derivative(m, x, f, k[0]);
    for (int j = 1; j < 4; ++j) {
      const S w = j == 3 ? dt : dt * 0.5;
      for (int i = 0; i < 6; ++i) y[i] = x[i] + w * k[j - 1][i];
      derivative(m, y, f, k[j]);
    }
    for (int i = 0; i < 6; ++i) x[i] += dt / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
  }
  for (int i = 0; i < 6; ++i) out[i] = x[i];
}

constexpr int kSteps = 4;  // RK4 steps per interval

// Single shooting over the unknowns z = [w (2 per interval: the thrust is T u(w), u the unit vector of stereographic
// coordinates w about the interval's reference direction d: u(0) = d, u -> -d as |w| -> inf), leg durations (1 per leg),
// per gate the crossing coordinates a, b (the crossing is centre + half_w sin(a) width + half_h sin(b) height)
// and a slack s]. Constraints c(z) = 0, 4 per gate: the leg's end position minus its crossing, and the speed
// along the race normal minus s^2 (crossing in the race direction).
struct Shooting {
  const Model& m;
  const std::vector<Opening>& gates;
  State start;
  int nodes;
  std::vector<Eigen::Matrix3d> frames;  // per interval: reference direction d and two unit vectors normal to it

  // The frame about direction d (w = 0 there).
  static Eigen::Matrix3d frame(const Vector3d& d) {
    Vector3d e1 = d.cross(std::abs(d.z()) < 0.9 ? Vector3d::UnitZ() : Vector3d::UnitX()).normalized();
    return (Eigen::Matrix3d() << d, e1, d.cross(e1)).finished();
  }
  template <typename S>
  void direction(int i, const S* w, S* u) const {
    const S n2 = w[0] * w[0] + w[1] * w[1];
    for (int a = 0; a < 3; ++a)
      u[a] = ((1.0 - n2) * frames[i](a, 0) + 2.0 * (w[0] * frames[i](a, 1) + w[1] * frames[i](a, 2))) / (1.0 + n2);
  }

  int legs() const { return static_cast<int>(gates.size()); }
  int size() const { return 2 * legs() * nodes + 4 * legs(); }
  int timeIndex(int leg) const { return 2 * legs() * nodes + leg; }
  int crossingIndex(int leg) const { return 2 * legs() * nodes + legs() + 3 * leg; }  // a, b, s
  Vector3d thrust(const Eigen::VectorXd& z, int i) const {
    Vector3d u;
    direction(i, z.data() + 2 * i, u.data());
    return m.thrust * u;
  }
  Vector3d crossing(const Eigen::VectorXd& z, int k) const {
    const Opening& g = gates[k];
    const double a = z[crossingIndex(k)], b = z[crossingIndex(k) + 1];
    return g.center + g.half_w * std::sin(a) * g.width + g.half_h * std::sin(b) * g.height;
  }

  // c (4 per gate) and, if jac, dc/dz by forward sensitivities; states: every node's state (optional); steps:
  // RK4 steps per interval (without jac).
  void evaluate(const Eigen::VectorXd& z, Eigen::VectorXd* c, Eigen::MatrixXd* jac,
                std::vector<State>* states = nullptr, int steps = kSteps) const {
    using Jet = ceres::Jet<double, 9>;  // d/d(x (6), w (2), h)
    const int n = size();
    State x = start;
    Eigen::MatrixXd sens;  // d x / d z, 6 x n
    if (jac) {
      sens = Eigen::MatrixXd::Zero(6, n);
      jac->setZero(4 * legs(), n);
    }
    c->resize(4 * legs());
    if (states) states->assign(1, x);
    for (int k = 0; k < legs(); ++k) {
      const double h = z[timeIndex(k)] / nodes;
      for (int j = 0; j < nodes; ++j) {
        const int i = k * nodes + j;
        if (!jac) {
          integrate(m, x.data(), thrust(z, i).data(), h, steps, x.data());
        } else {
          Jet xj[6], wj[2] = {Jet(z[2 * i], 6), Jet(z[2 * i + 1], 7)}, fj[3], hj(h, 8);
          for (int a = 0; a < 6; ++a) xj[a] = Jet(x[a], a);
          direction(i, wj, fj);
          for (int a = 0; a < 3; ++a) fj[a] *= m.thrust;
          integrate(m, xj, fj, hj, kSteps, xj);
          Eigen::Matrix<double, 6, 6> dx;
          Eigen::Matrix<double, 6, 3> dw;  // w, h
          for (int a = 0; a < 6; ++a) {
            x[a] = xj[a].a;
            dx.row(a) = xj[a].v.head<6>();
            dw.row(a) = xj[a].v.tail<3>();
          }
          sens.leftCols(2 * i) = dx * sens.leftCols(2 * i);  // later thrusts do not act yet
          sens.middleCols(timeIndex(0), k + 1) = dx * sens.middleCols(timeIndex(0), k + 1);
          sens.middleCols<2>(2 * i) = dw.leftCols<2>();
          sens.col(timeIndex(k)) += dw.col(2) / nodes;
        }
        if (states) states->push_back(x);
      }
      const Opening& g = gates[k];
      const int ci = crossingIndex(k);
      c->segment<3>(4 * k) = Vector3d(x[0], x[1], x[2]) - crossing(z, k);
      (*c)[4 * k + 3] = g.normal.dot(Vector3d(x[3], x[4], x[5])) - z[ci + 2] * z[ci + 2];
      if (jac) {
        jac->middleRows<3>(4 * k) = sens.topRows<3>();
        jac->row(4 * k + 3) = g.normal.transpose() * sens.bottomRows<3>();
        jac->block<3, 1>(4 * k, ci) = -g.half_w * std::cos(z[ci]) * g.width;
        jac->block<3, 1>(4 * k, ci + 1) = -g.half_h * std::cos(z[ci + 1]) * g.height;
        (*jac)(4 * k + 3, ci + 2) = -2.0 * z[ci + 2];
      }
    }
  }
};

struct Solution {
  double lap = INFINITY, gap = INFINITY, top_speed = 0;  // gap: the check's largest miss of a crossing, m
  Eigen::VectorXd z;
  std::vector<Eigen::Matrix3d> frames;  // the problem's, for z
};

// Hermite legs through the gate centres, V_k = cruise * normal_k, from rest; each interval's thrust direction
// from the Hermite acceleration at its middle.
Eigen::VectorXd initialGuess(Shooting& p, double cruise) {
  Eigen::VectorXd z = Eigen::VectorXd::Zero(p.size());
  p.frames.clear();
  Vector3d p0(p.start[0], p.start[1], p.start[2]), v0 = Vector3d::Zero();
  for (int k = 0; k < p.legs(); ++k) {
    const Vector3d p1 = p.gates[k].center, v1 = cruise * p.gates[k].normal;
    const double T = (k == 0 ? 2.0 : 1.0) * std::max(0.5, (p1 - p0).norm()) / cruise;
    z[p.timeIndex(k)] = T;
    z[p.crossingIndex(k) + 2] = std::sqrt(cruise);
    for (int j = 0; j < p.nodes; ++j) {
      const double u = (j + 0.5) / p.nodes, u2 = u * u;
      const Vector3d v = ((6 * u2 - 6 * u) * p0 + (3 * u2 - 4 * u + 1) * T * v0 + (-6 * u2 + 6 * u) * p1 +
                          (3 * u2 - 2 * u) * T * v1) / T;
      const Vector3d a = ((12 * u - 6) * p0 + (6 * u - 4) * T * v0 + (-12 * u + 6) * p1 + (6 * u - 2) * T * v1) / (T * T);
      const Vector3d f = a + Vector3d(0, 0, p.m.g) + p.m.c * v.norm() * v;
      p.frames.push_back(Shooting::frame(f.norm() > 1e-9 ? Vector3d(f.normalized()) : Vector3d::UnitZ()));
    }
    p0 = p1;
    v0 = v1;
  }
  return z;
}

// Minimum lap from z0 by sequential quadratic programming: equality constraints c(z) = 0, the lap sum of the
// leg durations; the quadratic model's Hessian an inverse BFGS approximation H of the Lagrangian's (Powell's
// damping keeps it positive definite); the step d = -H (g + J' l), (J H J') l = c - J H g; an l1 merit
// function with backtracking and a second-order correction.
Solution solve(Shooting& p, Eigen::VectorXd z) {
  const int n = p.size(), legs = p.legs();
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(n);  // of the lap
  for (int k = 0; k < legs; ++k) grad[p.timeIndex(k)] = 1.0;
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(n, n), J, J1;
  Eigen::VectorXd c, c1, lambda = Eigen::VectorXd::Zero(4 * legs), Hy(n);
  Eigen::MatrixXd HJ(n, 4 * legs);
  p.evaluate(z, &c, &J);
  double mu = 1.0;  // merit weight, kept above |lambda|
  auto lap = [&](const Eigen::VectorXd& v) { return grad.dot(v); };
  std::vector<double> history;  // the lap at each iteration
  bool fresh = true;            // H is a scaled identity
  for (int it = 0; it < 1000; ++it) {
    HJ.noalias() = H * J.transpose();
    const Eigen::LDLT<Eigen::MatrixXd> schur(J * HJ);
    const Eigen::VectorXd Hg = H * grad;
    lambda = schur.solve(c - J * Hg);
    const Eigen::VectorXd kkt = grad + J.transpose() * lambda, d = -H * kkt;  // B d = -kkt
    history.push_back(lap(z));
    if (kkt.lpNorm<Eigen::Infinity>() < 1e-7 ||  // stationary, or the lap no longer moves
        (it >= 25 && c.lpNorm<Eigen::Infinity>() < 1e-4 &&
         std::abs(history[it - 25] - history.back()) < 1e-6 * history.back()))
      break;
    mu = std::max(mu, 1.1 * lambda.lpNorm<Eigen::Infinity>());
    const double merit = lap(z) + mu * c.lpNorm<1>(), slope = grad.dot(d) - mu * c.lpNorm<1>();
    // A step moves no direction's or crossing's coordinates by more than `turn`, no duration by more than half.
    const double turn = 0.6;
    double alpha = 1.0;
    for (int i = 0; i < legs * p.nodes; ++i) alpha = std::min(alpha, turn / (d.segment<2>(2 * i).norm() + 1e-300));
    for (int k = 0; k < legs; ++k) {
      alpha = std::min(alpha, 0.5 * z[p.timeIndex(k)] / (std::abs(d[p.timeIndex(k)]) + 1e-300));
      alpha = std::min(alpha, turn / (d.segment<3>(p.crossingIndex(k)).lpNorm<Eigen::Infinity>() + 1e-300));
    }
    Eigen::VectorXd z1, Bs;  // B (z1 - z)
    bool accepted = false;
    for (int tries = 0; tries < 40 && !accepted; ++tries, alpha *= 0.5) {
      z1 = z + alpha * d;
      Bs = -alpha * kkt;
      p.evaluate(z1, &c1, nullptr);
      accepted = lap(z1) + mu * c1.lpNorm<1>() <= merit + 1e-4 * alpha * slope;
      if (!accepted) {  // second-order correction: back onto c = 0 along the constraints' normals
        const Eigen::VectorXd q = schur.solve(c1), z2 = z1 - HJ * q;
        Eigen::VectorXd c2;
        p.evaluate(z2, &c2, nullptr);
        if (lap(z2) + mu * c2.lpNorm<1>() <= merit + 1e-4 * alpha * slope) {
          z1 = z2;
          Bs -= J.transpose() * q;
          accepted = true;
        }
      }
    }
    if (!accepted) {  // the model misleads: start it again from a scaled identity
      if (fresh) break;
      H = Eigen::MatrixXd::Identity(n, n) * (H.trace() / n);
      fresh = true;
      continue;
    }
    p.evaluate(z1, &c1, &J1);
    const Eigen::VectorXd step = z1 - z;
    Eigen::VectorXd y = (J1 - J).transpose() * lambda;  // the lap's gradient is constant
    const double sBs = step.dot(Bs), sy = step.dot(y);
    if (sy < 0.2 * sBs) y = (0.8 * sBs / (sBs - sy)) * y + (1.0 - 0.8 * sBs / (sBs - sy)) * Bs;
    const double rho = 1.0 / step.dot(y);
    if (std::isfinite(rho) && rho > 0) {
      if (fresh) H *= 1.0 / (rho * y.squaredNorm());  // the identity scaled to the curvature seen
      Hy.noalias() = H * y;
      H.noalias() += (rho * rho * y.dot(Hy) + rho) * step * step.transpose();
      H.noalias() -= rho * Hy * step.transpose();
      H.noalias() -= rho * step * Hy.transpose();
      fresh = false;
    }
    z = z1;
    c = c1;
    J = J1;
    bool rebased = false;  // a direction far from its reference: about itself again (and the model afresh)
    for (int i = 0; i < legs * p.nodes; ++i)
      if (z.segment<2>(2 * i).norm() > 1.0) {
        p.frames[i] = Shooting::frame(p.thrust(z, i) / p.m.thrust);
        z.segment<2>(2 * i).setZero();
        rebased = true;
      }
    if (rebased) {
      p.evaluate(z, &c, &J);
      H = Eigen::MatrixXd::Identity(n, n) * (H.trace() / n);
      fresh = true;
    }
  }
  for (int k = 0; k < 10 && c.lpNorm<Eigen::Infinity>() > 1e-10; ++k) {  // Newton steps onto c = 0
    HJ.noalias() = H * J.transpose();
    z -= HJ * (J * HJ).ldlt().solve(c);
    p.evaluate(z, &c, &J);
  }
  Solution s{INFINITY, INFINITY, 0, z, p.frames};
  if (c.lpNorm<Eigen::Infinity>() < 1e-9) s.lap = lap(z);
  return s;
}

// Integrates the solution's thrust from rest, 16 RK4 steps per interval: the largest distance between where
// the point mass is at each leg's end and its crossing point, and the top speed; NaN if a gate is crossed
// against its race normal.
void check(const Shooting& p, Solution* s) {
  std::vector<State> states;
  Eigen::VectorXd c;
  p.evaluate(s->z, &c, nullptr, &states, 16);
  s->gap = s->top_speed = 0;
  for (const State& x : states) s->top_speed = std::max(s->top_speed, Vector3d(x[3], x[4], x[5]).norm());
  for (int k = 0; k < p.legs(); ++k) {
    const State& x = states[(k + 1) * p.nodes];  // at the leg's end
    s->gap = std::max(s->gap, c.segment<3>(4 * k).norm());
    if (Vector3d(x[3], x[4], x[5]).dot(p.gates[k].normal) <= 0) s->gap = NAN;
  }
}

std::vector<Opening> openings(const dr::Course& course, double radius) {
  std::vector<Opening> out;
  const std::vector<dr::Gate> race = course.trueRaceGates();
  for (size_t k = 0; k < race.size(); ++k) {
    const dr::Gate& g = race[k];
    Opening o{g.name, g.center(), g.widthAxis(), g.heightAxis(), Vector3d::Zero(), g.halfWidth() - radius,
              g.halfHeight() - radius};
    if (o.half_w <= 0 || o.half_h <= 0)
      throw std::runtime_error("gate " + g.name + ": opening smaller than twice the radius");
    o.normal = o.width.cross(o.height).normalized();
    const Vector3d prev = k == 0 ? course.initPosition() : race[k - 1].center();
    Vector3d along = (k + 1 < race.size() ? race[k + 1].center() : g.center()) - prev;
    if (along.norm() < 1e-9) along = g.center() - prev;
    if (o.normal.dot(along) < 0) o.normal = -o.normal;
    out.push_back(o);
  }
  out.back().center -= course.gateWidth() * out.back().normal;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string course_file, courses_dir, vehicle_file = dr::repositoryRoot() + "/config/vehicle/flightgoggles.yaml";
  std::string data, csv, trajectory;
  std::vector<Draw> draws;
  double thrust = 0, radius = -1;
  int nodes = 16, starts = 3;
  bool quiet = false;
  const std::map<std::string, std::string*> texts{{"--course", &course_file}, {"--courses", &courses_dir},
      {"--vehicle", &vehicle_file}, {"--data", &data}, {"--csv", &csv}, {"--trajectory", &trajectory}};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (texts.count(a)) *texts.at(a) = next();
    else if (a == "--seeds" || a == "--gates-dir") {  // draws of every such flag, in order
      const std::vector<Draw> more = a == "--seeds" ? parseSeeds(next()) : parseGatesDir(next());
      draws.insert(draws.end(), more.begin(), more.end());
    } else if (a == "--thrust") thrust = number(a, next(), 10.0, 1000.0);
    else if (a == "--radius") radius = number(a, next(), 0.0, 10.0);
    else if (a == "--nodes") nodes = static_cast<int>(number(a, next(), 2, 1000));
    else if (a == "--starts") starts = static_cast<int>(number(a, next(), 1, 20));
    else if (a == "--quiet") quiet = true;
    else usage(a == "--help" || a == "-h" ? "help" : "unknown argument " + a);
  }
  if (!course_file.empty() && !courses_dir.empty()) usage("--course and --courses exclude each other");
  if (draws.empty()) draws.push_back({"nominal", "nominal", 0, ""});
  try {
    const dr::VehicleParams vp = dr::VehicleParams::fromYaml(dr::YamlFile::load(vehicle_file));
    const Model model{thrust > 0 ? thrust : vp.maxThrust() / vp.mass, vp.gravity, vp.drag_coefficient};
    if (model.thrust <= model.g) usage("--thrust must exceed gravity");
    if (radius < 0) radius = vp.collider_radius;
    std::vector<std::filesystem::path> files{course_file.empty() ? dr::Course::defaultFile() : course_file};
    if (!courses_dir.empty()) files = yamlFiles("--courses", courses_dir);
    if (files.empty()) usage("no course files (*.yaml) in " + courses_dir);
    FILE* table = csv.empty() ? nullptr : std::fopen(csv.c_str(), "w");
    if (!csv.empty() && !table) throw std::runtime_error(csv + ": cannot write");
    if (table) std::fprintf(table, "course,kind,seed,file,thrust,radius,nodes,bound,slowest_start,top_speed,converged,gap,seconds\n");
    std::printf("point_mass_bound: T %.2f m/s^2, g %.2f, drag %.3f 1/m, radius %.2f m, %d nodes a leg, %d starts\n",
                model.thrust, model.g, model.c, radius, nodes, starts);
    std::vector<double> all;
    int failed = 0;
    for (const std::filesystem::path& f : files) {
      dr::Course course = dr::Course::loadFile(f, data);
      for (const Draw& d : draws) {
        applyDraw(d, 1.0, &course);
        const std::vector<Opening> gates = openings(course, radius);
        const auto t0 = std::chrono::steady_clock::now();
        const State start{course.initPosition().x(), course.initPosition().y(), course.initPosition().z(), 0, 0, 0};
        Shooting problem{model, gates, start, nodes, {}};
        Solution best;
        double slowest = 0;  // the slowest converged start's lap
        int converged = 0;
        std::string laps;
        for (int k = 0; k < starts; ++k) {
          const double cruise = starts == 1 ? 8.0 : 8.0 + 12.0 * k / (starts - 1);
          Solution s = solve(problem, initialGuess(problem, cruise));
          check(problem, &s);
          const bool ok = s.gap < 1e-4;
          char b[32];
          std::snprintf(b, sizeof b, ok ? " %.3f" : " (%.3f)", s.lap);
          laps += b;
          converged += ok;
          if (ok) slowest = std::max(slowest, s.lap);
          if (ok && s.lap < best.lap) best = s;
        }
        const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const std::string label = course.challengeName() + " " + d.label;
        if (!converged) ++failed;
        else all.push_back(best.lap);
        if (!quiet || !converged)
          std::printf("%-40s bound %7.3f s  top speed %5.2f m/s  check gap %.1e m  starts:%s  (%.2f s)\n", label.c_str(),
                      best.lap, best.top_speed, best.gap, laps.c_str(), sec);
        if (table)
          std::fprintf(table, "%s,%s,%llu,%s,%.4f,%.4f,%d,%.6f,%.6f,%.4f,%d,%.2e,%.3f\n", course.challengeName().c_str(),
                       d.kind.c_str(), static_cast<unsigned long long>(d.seed), d.file.c_str(), model.thrust, radius, nodes, best.lap, slowest,
                       best.top_speed, converged, best.gap, sec);
        if (!trajectory.empty() && converged) {  // the last course and draw solved
          FILE* tf = std::fopen(trajectory.c_str(), "w");
          if (!tf) throw std::runtime_error(trajectory + ": cannot write");
          std::fprintf(tf, "t,x,y,z,vx,vy,vz,fx,fy,fz,gate,a,b\n");
          std::vector<State> states;
          Eigen::VectorXd c;
          problem.frames = best.frames;
          problem.evaluate(best.z, &c, nullptr, &states);
          double t = 0;
          for (size_t i = 0; i < states.size(); ++i) {
            const State& x = states[i];
            const int leg = i == 0 ? 0 : static_cast<int>(i - 1) / nodes;
            const Vector3d f = i + 1 < states.size() ? problem.thrust(best.z, static_cast<int>(i)) : Vector3d::Zero();
            std::fprintf(tf, "%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f", t, x[0], x[1], x[2], x[3], x[4], x[5],
                         f.x(), f.y(), f.z());
            if (i > 0 && i % nodes == 0) {
              const Opening& g = gates[leg];
              const double a = best.z[problem.crossingIndex(leg)], b = best.z[problem.crossingIndex(leg) + 1];
              std::fprintf(tf, ",%s,%.9f,%.9f\n", g.name.c_str(), g.half_w * std::sin(a), g.half_h * std::sin(b));
            } else {
              std::fprintf(tf, ",,,\n");
            }
            if (i + 1 < states.size()) t += best.z[problem.timeIndex(static_cast<int>(i) / nodes)] / nodes;
          }
          std::fclose(tf);
        }
      }
    }
    if (table) std::fclose(table);
    if (all.size() > 1)
      std::printf("point_mass_bound: %zu bounds, median %.3f s, min %.3f, max %.3f\n", all.size(), percentile(all, 0.5),
                  percentile(all, 0), percentile(all, 1));
    if (failed) std::printf("point_mass_bound: %d without a converged start\n", failed);
    return failed ? 3 : 0;
  } catch (const std::exception& e) {
    std::cerr << "point_mass_bound: " << e.what() << "\n";
    return 1;
  }
}
