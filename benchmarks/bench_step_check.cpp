// Throughput of the certified step checks. Prints one CSV line per case:
// case,checks,seconds,ns_per_check,checks_per_second,accepted_fraction
// With an argument, only that case runs (bench_step_check deformation: for perf record).
// Inputs are seeded grid moves (each leader moves by (hx, hy) * 10 m, hx, hy in {-1, 0, 1}) of
// the paper's cluster shapes, so accept/reject branches mix as they do inside the A*.
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "mccd/geometry/convex_polygon.hpp"
#include "mccd/safety/step_checker.hpp"

using namespace mccd;

namespace {

constexpr int kInputs = 4096;
constexpr double kGrid = 10.0;

struct Step {
  Triangle from, to;
};

Triangle translate(const Triangle& t, const Vec2& by) { return {t[0] + by, t[1] + by, t[2] + by}; }

Step grid_move(std::mt19937_64& gen, const Triangle& base) {
  std::uniform_int_distribution<int> h(-1, 1);
  Step s{base, base};
  for (int l = 0; l < 3; ++l) s.to[l] += kGrid * Vec2(h(gen), h(gen));
  return s;
}

// Only the case named on the command line runs when one is given (to profile one case alone).
const char* g_only = nullptr;

template <class F>
void run(const char* name, const std::vector<Step>& a, const std::vector<Step>& b, F&& check) {
  if (g_only != nullptr && std::string(g_only) != name) return;
  // Warm up, then time enough repetitions for ~0.3 s.
  long accepted = 0;
  for (std::size_t i = 0; i < a.size(); ++i) accepted += check(a[i], b[i]);
  long reps = 1;
  double seconds = 0;
  for (;;) {
    accepted = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (long r = 0; r < reps; ++r)
      for (std::size_t i = 0; i < a.size(); ++i) accepted += check(a[i], b[i]);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (seconds > 0.3) break;
    reps *= 2;
  }
  const double checks = static_cast<double>(reps) * static_cast<double>(a.size());
  std::printf("%s,%.0f,%.6f,%.2f,%.0f,%.3f\n", name, checks, seconds, 1e9 * seconds / checks, checks / seconds,
              static_cast<double>(accepted) / checks);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) g_only = argv[1];
  const Triangle c1{Vec2(10, 10), Vec2(40, 30), Vec2(10, 50)};
  const Triangle c2{Vec2(100, 10), Vec2(100, 40), Vec2(70, 30)};
  SafetyProblem p;
  p.airspace = {-1000, 1000, -1000, 1000};
  p.clusters = {{c1, 0.5, 0.2472, 0.5, "c1"}, {c2, 0.5, 0.1198, 0.5, "c2"}};
  p.nfzs = {make_convex_polygon({Vec2(90, 50), Vec2(100, 60), Vec2(85, 60)}, "nfz")};
  const StepChecker checker(p);

  std::mt19937_64 gen(12345);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Step> own, near_nfz, far_nfz, pair_a, pair_b, sep_a, sep_b;
  for (int i = 0; i < kInputs; ++i) {
    own.push_back(grid_move(gen, translate(c1, Vec2(100 * u(gen), 100 * u(gen)))));
    // NFZ inside the swept box (inflated by the clearance): the exact path runs.
    for (;;) {  // keep only placements whose swept box comes within the clearance of the NFZ's box
      const Step s = grid_move(gen, translate(c1, Vec2(62 + 30 * u(gen), 12 + 30 * u(gen))));
      Vec2 lo = s.from[0], hi = lo;
      for (int l = 0; l < 3; ++l) {
        lo = lo.cwiseMin(s.from[l]).cwiseMin(s.to[l]);
        hi = hi.cwiseMax(s.from[l]).cwiseMax(s.to[l]);
      }
      const Vec2 gap = (p.nfzs[0].lower - hi).cwiseMax(lo - p.nfzs[0].upper).cwiseMax(Vec2::Zero());
      if (gap.norm() < 0.7472) {
        near_nfz.push_back(s);
        break;
      }
    }
    far_nfz.push_back(grid_move(gen, translate(c1, Vec2(-200 + 20 * u(gen), 20 * u(gen)))));
    // Cluster 2 placed so the two swept boxes overlap, but not so close that the pair is hopeless.
    pair_a.push_back(grid_move(gen, c1));
    pair_b.push_back(grid_move(gen, translate(c2, Vec2(-38 + 8 * u(gen), 8 + 8 * u(gen)))));
    sep_a.push_back(grid_move(gen, c1));
    sep_b.push_back(grid_move(gen, translate(c2, Vec2(100 + 20 * u(gen), 20 * u(gen)))));
  }
  long overlapping = 0;
  for (int i = 0; i < kInputs; ++i) {
    Vec2 lo1 = pair_a[i].from[0], hi1 = lo1, lo2 = pair_b[i].from[0], hi2 = lo2;
    for (int l = 0; l < 3; ++l) {
      lo1 = lo1.cwiseMin(pair_a[i].from[l]).cwiseMin(pair_a[i].to[l]);
      hi1 = hi1.cwiseMax(pair_a[i].from[l]).cwiseMax(pair_a[i].to[l]);
      lo2 = lo2.cwiseMin(pair_b[i].from[l]).cwiseMin(pair_b[i].to[l]);
      hi2 = hi2.cwiseMax(pair_b[i].from[l]).cwiseMax(pair_b[i].to[l]);
    }
    overlapping += (lo1.array() <= hi2.array() + 1.4).all() && (lo2.array() <= hi1.array() + 1.4).all();
  }
  std::fprintf(stderr, "pair inputs with overlapping swept boxes: %ld of %d\n", overlapping, kInputs);

  std::printf("case,checks,seconds,ns_per_check,checks_per_second,accepted_fraction\n");
  run("deformation", own, own,
      [&](const Step& s, const Step&) { return checker.deformation_ok(0, s.from.data(), s.to.data()); });
  run("nfz_boxes_overlap", near_nfz, near_nfz,
      [&](const Step& s, const Step&) { return checker.nfz_ok(0, 0, s.from.data(), s.to.data()); });
  run("nfz_boxes_separate", far_nfz, far_nfz,
      [&](const Step& s, const Step&) { return checker.nfz_ok(0, 0, s.from.data(), s.to.data()); });
  run("pair_boxes_overlap", pair_a, pair_b, [&](const Step& a, const Step& b) {
    return checker.pair_ok(0, 1, a.from.data(), a.to.data(), b.from.data(), b.to.data());
  });
  run("pair_boxes_separate", sep_a, sep_b, [&](const Step& a, const Step& b) {
    return checker.pair_ok(0, 1, a.from.data(), a.to.data(), b.from.data(), b.to.data());
  });
  run("cluster_step_valid", near_nfz, near_nfz,
      [&](const Step& s, const Step&) { return checker.cluster_step_valid(0, s.from.data(), s.to.data()); });
  return 0;
}
