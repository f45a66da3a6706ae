#include "mccd/dynamics/controller_gains.hpp"

#include <cmath>
#include <string>

#include "mccd/core/errors.hpp"

namespace mccd {

void ControllerGains::validate() const {
  const double g[4] = {g1, g2, g3, g4};
  for (int i = 0; i < 4; ++i)
    require(std::isfinite(g[i]), "gains: g" + std::to_string(i + 1) + " must be finite, got " + fmt(g[i]));
  require(std::isfinite(k_psi) && k_psi > 0, "gains: k_psi must be finite and > 0, got " + fmt(k_psi));
  require(std::isfinite(k_psi_dot) && k_psi_dot > 0, "gains: k_psi_dot must be finite and > 0, got " + fmt(k_psi_dot));
}

}  // namespace mccd
