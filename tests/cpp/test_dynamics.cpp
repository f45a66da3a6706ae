#include <doctest/doctest.h>

#include <cmath>
#include <complex>
#include <unsupported/Eigen/MatrixFunctions>

#include "mccd/core/errors.hpp"
#include "mccd/dynamics/feedback_linearisation.hpp"
#include "mccd/dynamics/outer_loop.hpp"
#include "mccd/dynamics/quadcopter_model.hpp"
#include "mccd/dynamics/rk4.hpp"
#include "mccd/dynamics/sincos.hpp"
#include "mccd/dynamics/theorem3.hpp"
#include "test_support.hpp"

using namespace mccd;

namespace {

QuadState random_state(test::Rng& rng) {
  QuadState x;
  for (int c = 0; c < 3; ++c) {
    x[kRx + c] = rng.uniform(-20, 20);
    x[kVx + c] = rng.uniform(-3, 3);
  }
  x[kThrust] = rng.uniform(4, 16);
  x[kPhi] = rng.uniform(-0.7, 0.7);
  x[kTheta] = rng.uniform(-0.7, 0.7);
  x[kPsi] = rng.uniform(-3, 3);
  x[kThrustRate] = rng.uniform(-2, 2);
  x[kPhiRate] = rng.uniform(-1, 1);
  x[kThetaRate] = rng.uniform(-1, 1);
  x[kPsiRate] = rng.uniform(-1, 1);
  return x;
}

// Under constant inputs F, phi, theta, psi are exact quadratics in time, so r''(t) is known in
// closed form along the trajectory; differentiating it numerically checks r''' and r''''.
Eigen::Vector3d acceleration_along(const QuadState& x0, const QuadInput& u, double t) {
  QuadState x = x0;
  for (int c = 0; c < 4; ++c) x[kThrust + c] = x0[kThrust + c] + x0[kThrustRate + c] * t + 0.5 * u[c] * t * t;
  return acceleration(x);
}

}  // namespace

TEST_CASE("fast_sincos matches libm") {
  test::Rng rng(1);
  double worst = 0;
  for (int trial = 0; trial < 100000; ++trial) {
    const double x = trial < 50000 ? rng.uniform(-4, 4) : rng.uniform(-1000, 1000);
    double s, c;
    fast_sincos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  CHECK(worst < 1e-15);
  const double pi = 3.14159265358979323846;
  for (int k = -8; k <= 8; ++k) {
    double s, c;
    fast_sincos(k * pi / 4, s, c);
    CHECK(std::abs(s - std::sin(k * pi / 4)) < 1e-15);
    CHECK(std::abs(c - std::cos(k * pi / 4)) < 1e-15);
  }
}

TEST_CASE("hover is an equilibrium of the model and of the closed loop") {
  const QuadState x = hover_state(Eigen::Vector3d(3, -4, 10));
  CHECK(quadcopter_rhs(x, QuadInput::Zero()).cwiseAbs().maxCoeff() == 0.0);
  DesiredDerivatives d = DesiredDerivatives::Zero();
  d.col(0) = x.head<3>();
  for (double mu4 : {0.0, 1.0}) {
    const QuadInput u = control_inputs(x, d, mu4, ControllerGains{});
    CHECK(u.cwiseAbs().maxCoeff() < 1e-15);
  }
  // Tilted hover is not an equilibrium: the thrust axis has a horizontal part.
  QuadState tilted = x;
  tilted[kPhi] = 0.1;
  CHECK(quadcopter_rhs(tilted, QuadInput::Zero())[kVy] != doctest::Approx(0.0));
}

TEST_CASE("jerk, M and N match finite differences of r'' along the model's trajectory") {
  test::Rng rng(7);
  const double h = 1e-2;
  for (int trial = 0; trial < 300; ++trial) {
    const QuadState x = random_state(rng);
    const QuadInput u(rng.uniform(-5, 5), rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
    const Eigen::Vector3d am2 = acceleration_along(x, u, -2 * h), am1 = acceleration_along(x, u, -h);
    const Eigen::Vector3d a0 = acceleration_along(x, u, 0), ap1 = acceleration_along(x, u, h);
    const Eigen::Vector3d ap2 = acceleration_along(x, u, 2 * h);
    // Fourth-order central differences: error O(h^4).
    const Eigen::Vector3d jerk_fd = (am2 - 8 * am1 + 8 * ap1 - ap2) / (12 * h);
    const Eigen::Vector3d snap_fd = (-am2 + 16 * am1 - 30 * a0 + 16 * ap1 - ap2) / (12 * h * h);
    CHECK((jerk(x) - jerk_fd).norm() < 1e-6 * (1 + jerk_fd.norm()));
    const FeedbackLinearisation fl = feedback_linearisation_MN(x, u[kUPsi]);
    const Eigen::Vector3d snap = fl.M * u.head<3>() + fl.N;
    CHECK((snap - snap_fd).norm() < 1e-5 * (1 + snap_fd.norm()));
    // The inverse used by the controller: inputs for a wanted r'''' reproduce it.
    const Eigen::Vector3d U(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10));
    const Eigen::Vector3d v = feedback_inputs(x, U, u[kUPsi]);
    CHECK((fl.M * v + fl.N - U).norm() < 1e-10 * (1 + U.norm()));
    CHECK(fl.M.determinant() == doctest::Approx(x[kThrust] * x[kThrust] * std::cos(x[kPhi])).epsilon(1e-10));
  }
}

TEST_CASE("feedback linearisation reports its singularities") {
  QuadState x = hover_state(Eigen::Vector3d::Zero());
  const Eigen::Vector3d U(1, 2, 3);
  x[kThrust] = 0;
  CHECK_THROWS_WITH_AS(feedback_inputs(x, U, 0), doctest::Contains("singular at F = 0"), NumericalError);
  x[kThrust] = kGravity;
  x[kPhi] = 1.5707963267948966;
  CHECK_THROWS_WITH_AS(feedback_inputs(x, U, 0), doctest::Contains("singular"), NumericalError);
  x[kPhi] = 0;
  x[kTheta] = -1.5707963267948966;
  CHECK_THROWS_WITH_AS(feedback_inputs(x, U, 0), doctest::Contains("90 deg"), NumericalError);
  x[kTheta] = 1.5;  // 86 deg: invertible
  CHECK_NOTHROW(feedback_inputs(x, U, 0));
}

TEST_CASE("RK4 error falls ~16x when the step halves on a closed-form ODE") {
  // x' = -t x, x(0) = 1: x(t) = exp(-t^2 / 2).
  auto error = [](double dt) {
    double x = 1.0;
    Rk4Workspace ws(1);
    const int steps = static_cast<int>(std::lround(2.0 / dt));
    for (int k = 0; k < steps; ++k)
      rk4_step([](double t, const double* s, double* d) { d[0] = -t * s[0]; }, k * dt, dt, &x, ws);
    return std::abs(x - std::exp(-2.0));
  };
  const double e1 = error(0.1), e2 = error(0.05), e3 = error(0.025);
  CHECK(e1 / e2 == doctest::Approx(16.0).epsilon(0.1));
  CHECK(e2 / e3 == doctest::Approx(16.0).epsilon(0.1));
}

TEST_CASE("a leader's tracking error follows e'''' + g1 e''' + g2 e'' + g3 e' + g4 e = 0") {
  // Desired: a smooth 3-D curve with analytic derivatives; start perturbed in every error state.
  const ControllerGains gains;
  const double w = 0.4;
  auto desired = [w](double t) {
    DesiredDerivatives d;
    for (int k = 0; k <= 4; ++k) {
      const double p = std::pow(w, k);
      // d^k/dt^k of sin(w t) = w^k sin(w t + k pi/2); likewise for cos.
      d(0, k) = (k == 0 ? 2.0 : 0.0) + 3.0 * p * std::sin(w * t + k * M_PI / 2);
      d(1, k) = 2.0 * p * std::cos(w * t + k * M_PI / 2);
      d(2, k) = (k == 0 ? 10.0 : 0.0) + 0.5 * std::pow(2 * w, k) * std::sin(2 * w * t + k * M_PI / 2);
    }
    return d;
  };
  QuadState x = hover_state(Eigen::Vector3d(2.3, 1.8, 10.1));
  x[kVx] = 0.2;
  x[kVz] = -0.1;
  x[kPhi] = 0.05;
  x[kTheta] = -0.08;
  x[kThrust] = 10.3;
  x[kThrustRate] = 0.4;
  x[kPhiRate] = 0.1;
  x[kThetaRate] = 0.05;

  // Initial error state (e, e', e'', e''') per axis, from the initial UAV state.
  const DesiredDerivatives d0 = desired(0);
  Eigen::Matrix<double, 4, 3> e0;
  e0.row(0) = (d0.col(0) - x.head<3>()).transpose();
  e0.row(1) = (d0.col(1) - x.segment<3>(kVx)).transpose();
  e0.row(2) = (d0.col(2) - acceleration(x)).transpose();
  e0.row(3) = (d0.col(3) - jerk(x)).transpose();
  Eigen::Matrix4d Ac = Eigen::Matrix4d::Zero();
  Ac(0, 1) = Ac(1, 2) = Ac(2, 3) = 1.0;
  Ac.row(3) << -gains.g4, -gains.g3, -gains.g2, -gains.g1;

  const double dt = 1e-3;
  Rk4Workspace ws(kStateSize);
  auto rhs = [&](double t, const double* s, double* ds) {
    const QuadState xs = Eigen::Map<const QuadState>(s);
    Eigen::Map<QuadState> out(ds);
    out = quadcopter_rhs(xs, control_inputs(xs, desired(t), 1.0, gains));
  };
  double worst = 0;
  for (int k = 1; k <= 8000; ++k) {
    rk4_step(rhs, (k - 1) * dt, dt, x.data(), ws);
    if (k % 500 != 0) continue;
    const double t = k * dt;
    const Eigen::Matrix<double, 4, 3> e = (Ac * t).exp() * e0;
    const Eigen::Vector3d err = desired(t).col(0) - x.head<3>();
    worst = std::max(worst, (err - e.row(0).transpose()).norm());
  }
  CHECK(e0.row(0).norm() > 0.3);  // a real perturbation
  CHECK(worst < 1e-8);
}

TEST_CASE("Theorem 3: roots, stable paper gains, unstable cases") {
  const ControllerGains paper;
  const Eigen::Vector4cd leader_roots = theorem3_roots(-1.0, paper);
  for (int i = 0; i < 4; ++i) {
    const std::complex<double> s = leader_roots[i];
    const std::complex<double> p = s * s * s * s + paper.g1 * s * s * s + paper.g2 * s * s + paper.g3 * s + paper.g4;
    CHECK(std::abs(p) < 1e-9 * (1 + std::pow(std::abs(s), 4)));
  }
  CHECK(leader_roots.real().maxCoeff() == doctest::Approx(-0.43238107).epsilon(1e-6));

  Eigen::VectorXcd mus(3);
  mus << -0.6, std::complex<double>(-1.2, 0.3), std::complex<double>(-1.2, -0.3);
  const Theorem3Result stable = theorem3(mus, paper);
  CHECK(stable.stable);
  CHECK(stable.max_real_part < 0);
  // The fastest pole is about mu g1 for the mu of largest modulus (|-1.2 + 0.3i| g1 = 38.3).
  CHECK(stable.max_root_magnitude == doctest::Approx(38.3).epsilon(0.05));

  // Routh-Hurwitz fails for g = (1, 1, 1, 1): g1 g2 g3 = 1 < g3^2 + g1^2 g4 = 2.
  ControllerGains ones;
  ones.g1 = ones.g2 = ones.g3 = ones.g4 = 1.0;
  const Theorem3Result bad = theorem3(Eigen::VectorXcd(), ones);
  CHECK_FALSE(bad.stable);
  CHECK(bad.worst_mu == std::complex<double>(-1.0));
  CHECK(bad.max_real_part > 0);

  // A positive eigenvalue of A (a non-Hurwitz A) is unstable with any positive gains.
  Eigen::VectorXcd positive(1);
  positive << 0.2;
  const Theorem3Result r = theorem3(positive, paper);
  CHECK_FALSE(r.stable);
  CHECK(r.worst_mu == std::complex<double>(0.2));

  Eigen::VectorXcd nan(1);
  nan << std::nan("");
  CHECK_THROWS_WITH_AS(theorem3(nan, paper), doctest::Contains("not finite"), InvalidInputError);
}

TEST_CASE("controller gains are validated by name") {
  ControllerGains g;
  CHECK_NOTHROW(g.validate());
  g.g3 = std::nan("");
  CHECK_THROWS_WITH_AS(g.validate(), doctest::Contains("g3"), InvalidInputError);
  g = ControllerGains{};
  g.k_psi_dot = 0;
  CHECK_THROWS_WITH_AS(g.validate(), doctest::Contains("k_psi_dot"), InvalidInputError);
}

TEST_CASE("outer loop: followers ignore the 4th-derivative column, leaders feed it forward") {
  DesiredDerivatives d = DesiredDerivatives::Zero();
  d.col(4) << 1, 2, 3;
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  const ControllerGains g;
  CHECK(outer_loop(d, 0.0, z, z, z, z, g).norm() == 0.0);
  CHECK((outer_loop(d, 1.0, z, z, z, z, g) - Eigen::Vector3d(1, 2, 3)).norm() == 0.0);
  d.col(0) << 1, 0, 0;
  CHECK(outer_loop(d, 0.0, z, z, z, z, g)[0] == doctest::Approx(g.g4));
}
