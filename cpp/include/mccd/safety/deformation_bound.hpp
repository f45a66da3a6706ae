#pragma once
/// The deformation condition of one cluster over a straight step, decided exactly: for every
/// beta in [0, 1], lambda1(Q(beta)) >= lambda_min and det Q(beta) > 0 (docs/safety.md#deformation-bound).
///
/// Along the step the leaders' edge matrix D(beta) = [p2 - p1, p3 - p1] is affine in beta and
/// Q = D D0^-1. Since D0 is invertible, Q^T Q - c^2 I and
///
///     N(beta) = D^T D - c^2 G,     G = D0^T D0,
///
/// are congruent (N = D0^T (Q^T Q - c^2 I) D0), so they have the same inertia (Sylvester): lambda1 >= c
/// exactly when the symmetric 2x2 matrix N is positive semi-definite, that is when
///
///     T(beta) = tr N >= 0   (a quadratic)   and   P(beta) = det N >= 0   (a quartic).
///
/// No inverse is formed, so every coefficient is a polynomial in the input doubles and can be
/// evaluated exactly. If N >= 0 throughout with c > 0, det Q never vanishes, so det Q > 0
/// throughout iff det D(0) has the sign of det D0.
///
/// The decision is a filtered predicate in the manner of Shewchuk's and CGAL's, in stages that
/// each run only where the one before cannot decide:
///  1. Filter: the Bernstein coefficients of T and P in plain floating point with one a-priori
///     rounding bound from the largest |D| entry. Decides when every coefficient clears the bound
///     (holds), or an end value is proven negative (fails).
///  2. Tracked: the same polynomials with a per-value rounding bound (polynomial.hpp's Tracked)
///     and Bernstein subdivision: decides everything not within rounding of the threshold.
///  3. Exact ends: the exact touches met in practice are at a step's ends (a triangle exactly at
///     lambda_min, a grid step onto the bound) or a pure translation. The end values of det D, T
///     and P are evaluated exactly (dyadic numbers, geometry/dyadic.hpp); an end whose float value
///     was within rounding is then split off, P = P(1) beta^n + (1 - beta) R with R's Bernstein
///     coefficients b_i n / (n - i) (and alike at 0), and R is certified in floating point: with
///     P(1) >= 0 exact, R >= 0 proves P >= 0.
///  4. Exact roots: rational arithmetic and Sturm sequences (exact_polynomial.hpp), for what is
///     left: a double root inside the step, the earliest witness of an end failure.
/// Every stage is sound, so the verdict is the exact truth whichever stage gives it: it does not
/// depend on the step's direction, and the only rejections that are not proven violations are
/// non-finite inputs (and, in principle, the exact stage's bisection budget).
#include <array>
#include <cstdint>
#include <memory>

#include "mccd/core/types.hpp"
#include "mccd/geometry/polynomial.hpp"

namespace mccd {

/// Which stage of the filtered predicate gave a verdict.
enum class DecisionStage { Filter, Tracked, ExactEnds, ExactRoots };

/// The verdict on the deformation condition over one step.
struct DeformationVerdict {
  bool holds = true;
  double witness = -1;  ///< when !holds: a beta where the condition fails (the earliest, to ~1e-9, if asked)
  bool decided = true;  ///< false: a non-finite input (or the exact stage's budget); rejected
  DecisionStage stage = DecisionStage::Filter;
};

/// How many deformation verdicts each stage gave, counted only while counting is on (off by
/// default: the hot path then pays one relaxed atomic load). Process-wide, for measurements.
struct DecisionStageCounts {
  std::uint64_t filter = 0, tracked = 0, exact_ends = 0, exact_roots = 0;
};
void set_decision_stage_counting(bool on);
DecisionStageCounts decision_stage_counts();
void reset_decision_stage_counts();

/// One cluster's reference data for the deformation condition.
class DeformationBound {
 public:
  /// `initial_leaders` must be non-degenerate and lambda_min in (0, 1] (validated by SafetyProblem).
  DeformationBound(const Triangle& initial_leaders, double lambda_min);

  /// The verdict over the step from3 -> to3 (three leaders each). With want_witness = false a
  /// failure's witness may be any failing beta (less work).
  DeformationVerdict decide(const Vec2* from3, const Vec2* to3, bool want_witness) const;

 private:
  struct Polynomials;  // T, P and det D(0) as Bernstein coefficients with tracked rounding bounds
  Polynomials tracked_polynomials(const Vec2* from3, const Vec2* to3) const;
  DeformationVerdict tracked(const Polynomials& polys, bool want_witness) const;
  DeformationVerdict exact_ends(const Polynomials& polys, const Vec2* from3, const Vec2* to3, bool want_witness) const;
  DeformationVerdict exact_roots(const Vec2* from3, const Vec2* to3, bool want_witness) const;

  Triangle initial_{};
  double c_ = 0;          // lambda_min
  Tracked cg_[3]{};       // c^2 G: entries (1,1), (2,2), (1,2), with their rounding magnitudes
  double cg_mag_ = 0;     // the largest of their magnitudes
  int det0_sign_ = 0;     // sign of det D0, exact
  struct ExactReference;  // c^2 G exactly (GMP numbers, kept out of this header)
  std::shared_ptr<const ExactReference> exact_;
};

}  // namespace mccd
