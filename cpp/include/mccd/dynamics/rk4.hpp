#pragma once
/// The classic fixed-step fourth-order Runge-Kutta method on a flat state of doubles. Independent
/// of the model: the swarm simulator and the tests (closed-form ODEs) use the same code.
#include <cstddef>
#include <utility>
#include <vector>

namespace mccd {

/// The three buffers one RK4 step needs, allocated once for a state of `size` doubles.
struct Rk4Workspace {
  explicit Rk4Workspace(std::size_t size) : slope(size), stage(size), sum(size) {}
  /// Largest state size the buffers hold.
  std::size_t size() const { return slope.size(); }
  std::vector<double> slope;  ///< k_i of the current stage
  std::vector<double> stage;  ///< x + c_i dt k_{i-1}
  std::vector<double> sum;    ///< x + dt sum b_i k_i so far
};

/// Advances the first n doubles of x (n <= ws.size(), the caller's precondition) from t to t + dt
/// for x' = f(t, x). `f(double t, const double* x, double* dxdt)` must write all n derivatives.
/// Allocation-free; global error O(dt^4) for smooth f.
template <class Rhs>
void rk4_step(Rhs&& f, double t, double dt, double* x, std::size_t n, Rk4Workspace& ws) {
  double* k = ws.slope.data();
  double* stage = ws.stage.data();
  double* sum = ws.sum.data();
  const double h2 = 0.5 * dt, h3 = dt / 3.0, h6 = dt / 6.0;
  f(t, static_cast<const double*>(x), k);
  for (std::size_t i = 0; i < n; ++i) {
    sum[i] = x[i] + h6 * k[i];
    stage[i] = x[i] + h2 * k[i];
  }
  f(t + h2, static_cast<const double*>(stage), k);
  for (std::size_t i = 0; i < n; ++i) {
    sum[i] += h3 * k[i];
    stage[i] = x[i] + h2 * k[i];
  }
  f(t + h2, static_cast<const double*>(stage), k);
  for (std::size_t i = 0; i < n; ++i) {
    sum[i] += h3 * k[i];
    stage[i] = x[i] + dt * k[i];
  }
  f(t + dt, static_cast<const double*>(stage), k);
  for (std::size_t i = 0; i < n; ++i) x[i] = sum[i] + h6 * k[i];
}

/// rk4_step on the whole workspace size: x holds ws.size() doubles.
template <class Rhs>
void rk4_step(Rhs&& f, double t, double dt, double* x, Rk4Workspace& ws) {
  rk4_step(std::forward<Rhs>(f), t, dt, x, ws.size(), ws);
}

}  // namespace mccd
