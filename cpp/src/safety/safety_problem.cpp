#include "mccd/safety/safety_problem.hpp"

#include <cmath>

#include "mccd/core/errors.hpp"

namespace mccd {

void Airspace::validate() const {
  require(std::isfinite(xmin) && std::isfinite(xmax) && std::isfinite(ymin) && std::isfinite(ymax),
          "airspace: bounds must be finite");
  require(xmin < xmax, "airspace: xmin = " + fmt(xmin) + " must be < xmax = " + fmt(xmax));
  require(ymin < ymax, "airspace: ymin = " + fmt(ymin) + " must be < ymax = " + fmt(ymax));
}

double Airspace::clearance(const Vec2& p) const {
  return std::min(std::min(p.x() - xmin, xmax - p.x()), std::min(p.y() - ymin, ymax - p.y()));
}

std::string SafetyProblem::cluster_name(int j) const {
  const std::string& n = clusters.at(static_cast<std::size_t>(j)).name;
  return n.empty() ? "cluster " + std::to_string(j + 1) : n;
}

void SafetyProblem::validate() const {
  airspace.validate();
  require(!clusters.empty(), "safety problem: needs at least one cluster");
  for (std::size_t j = 0; j < clusters.size(); ++j) {
    const ClusterSafety& c = clusters[j];
    const std::string who = cluster_name(static_cast<int>(j));
    for (int l = 0; l < 3; ++l)
      require(c.initial_leaders[l].allFinite(), who + ": initial leader " + std::to_string(l + 1) + " is not finite");
    const Triangle& t = c.initial_leaders;
    const double scale = std::max((t[1] - t[0]).squaredNorm(), (t[2] - t[0]).squaredNorm());
    require(std::abs(orient(t[0], t[1], t[2])) > 1e-12 * scale, who + ": initial leading triangle is degenerate");
    require(std::isfinite(c.lambda_min) && c.lambda_min > 0 && c.lambda_min <= 1,
            who + ": lambda_min must be in (0, 1], got " + fmt(c.lambda_min));
    require(std::isfinite(c.delta) && c.delta > 0, who + ": delta must be > 0, got " + fmt(c.delta));
    require(std::isfinite(c.eps) && c.eps > 0, who + ": eps must be > 0, got " + fmt(c.eps));
  }
  for (std::size_t o = 0; o < nfzs.size(); ++o) {
    require(nfzs[o].vertices.size() >= 3, "nfz " + std::to_string(o + 1) + ": needs at least 3 vertices");
  }
}

CheckMode parse_check_mode(const std::string& text) {
  if (text == "certified") return CheckMode::Certified;
  if (text == "paper") return CheckMode::Paper;
  throw InvalidInputError("check mode must be 'certified' or 'paper', got '" + text + "'");
}

std::string to_string(CheckMode mode) { return mode == CheckMode::Certified ? "certified" : "paper"; }

}  // namespace mccd
