// The box search of silbench calibrate (box_search.h): NLopt's DIRECT-L and Subplex and scans of
// single keys, in coordinates scaled to the unit box, on a sub-box of free keys at a time.
#include "silbench/experiments/calibrate/box_search.h"

#include <nlopt.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace silbench::experiments {

int SearchStageOf(const std::string& key) {
  const std::string prefix = "perception.detector.error_model.";
  if (key.rfind(prefix, 0) != 0) return 2;
  const std::string k = key.substr(prefix.size());
  for (const char* p : {"bias", "blur_bias", "noise_"}) {
    if (k.rfind(p, 0) == 0) return 0;
  }
  return 1;
}

namespace {

// What NLopt moves: the free keys (indices into the keys), the others held at `base` (unit
// coordinates of every key); it minimises the total or the stage-0 part.
struct SubBox {
  std::vector<std::size_t> free;
  std::vector<double> base;
  bool stage0 = false;
};

class Search {
 public:
  Search(const std::vector<SearchKey>& keys, const SearchObjective& f, const SearchProgress& p,
         int limit)
      : keys_(keys), f_(f), progress_(p), limit_(std::max(1, limit)) {}

  int evals() const { return evals_; }
  const std::vector<double>& best_unit() const { return best_u_; }
  SearchResult Result() const { return {Values(best_u_), best_f_, evals_}; }

  // Evaluates every key at unit coordinates u; returns the value the sub-box minimises (and, with
  // `residuals`, the stage-0 residuals).
  double At(const std::vector<double>& u, const SubBox& box,
            std::vector<double>* residuals = nullptr) {
    const SearchValue v = f_(Values(u));
    if (residuals) *residuals = box.stage0 ? v.stage0 : v.all;
    ++evals_;
    seen_.push_back({v.total, u});
    if (best_u_.empty() || v.total < best_f_) {
      best_f_ = v.total;
      best_u_ = u;
    }
    double g = v.total;
    if (box.stage0) {
      g = 0.0;
      for (const double r : v.stage0) g += r * r;
    }
    if (box_best_u_.empty() || g < box_best_f_) {
      box_best_f_ = g;
      box_best_u_ = u;
    }
    if (progress_) progress_(evals_, best_f_);
    return g;
  }

  // Starts a sub-box: its best point so far is `u` (evaluated here).
  // The first evaluation is made whatever the budget (a search has at least its start).
  void Begin(const SubBox& box, std::vector<double> u) {  // by value: u may be the best
    box_best_u_.clear();
    if (evals_ < limit_ || best_u_.empty()) {
      (void)At(u, box);
    } else {  // over budget: the sub-box starts from u as known, not evaluated again
      box_best_u_ = u;
      box_best_f_ = std::numeric_limits<double>::infinity();
    }
  }
  const std::vector<double>& box_best() const { return box_best_u_; }
  double box_best_f() const { return box_best_f_; }

  // One NLopt algorithm on the sub-box from its best point, with initial steps `step`.
  void Nlopt(nlopt_algorithm algorithm, const SubBox& box, int evals, double step) {
    const unsigned n = static_cast<unsigned>(box.free.size());
    evals = std::min(evals, limit_ - evals_);
    if (evals <= 0 || n == 0) return;
    nlopt_opt opt = nlopt_create(algorithm, n);
    if (!opt) throw std::runtime_error("NLopt could not create its optimiser");
    const std::vector<double> lo(n, 0.0), hi(n, 1.0), steps(n, step);
    std::vector<double> x(n);
    for (unsigned i = 0; i < n; ++i) x[i] = box_best_u_[box.free[i]];
    struct Call {
      Search* search;
      const SubBox* box;
    } call{this, &box};
    nlopt_set_lower_bounds(opt, lo.data());
    nlopt_set_upper_bounds(opt, hi.data());
    nlopt_set_min_objective(
        opt,
        [](unsigned m, const double* y, double*, void* data) {
          auto* c = static_cast<Call*>(data);
          try {
            std::vector<double> u = c->box->base;
            for (unsigned i = 0; i < m; ++i) u[c->box->free[i]] = std::clamp(y[i], 0.0, 1.0);
            return c->search->At(u, *c->box);
          } catch (...) {
            c->search->error_ = std::current_exception();
            return std::numeric_limits<double>::infinity();
          }
        },
        &call);
    nlopt_set_maxeval(opt, evals);
    // No tolerance on the objective: Err moves in steps of a frame's travel, and a stop on the
    // first flat stretch would end the search on a plateau.
    nlopt_set_xtol_abs1(opt, 1e-4);
    nlopt_set_initial_step(opt, steps.data());
    double f = 0.0;
    (void)nlopt_optimize(opt, x.data(), &f);
    nlopt_destroy(opt);
    if (error_) std::rethrow_exception(error_);
  }

  // Subplex from the sub-box's best point, restarted with halving steps while it improves or
  // the steps are coarse, until `evals` more evaluations are spent.
  void Local(SubBox box, int evals) {
    const int end = evals_ + evals;
    for (double step = 0.1; step >= 0.005 && evals_ < end;) {
      const double before = box_best_f_;
      box.base = box_best_u_;
      Nlopt(NLOPT_LN_SBPLX, box, end - evals_, step);
      if (!(box_best_f_ < before)) step *= 0.5;
    }
  }

  // Levenberg-Marquardt on the stage-0 residuals over the free keys, from unit point u, with
  // forward differences of `h` (above the objective's steps: Err moves by a frame's travel over
  // the cell's targets), for at most `evals` evaluations.
  void Marquardt(const SubBox& box, std::vector<double> u, int evals, double h = 0.02) {
    const int end = std::min(limit_, evals_ + evals);
    const std::size_t n = box.free.size();
    if (n == 0 || evals_ >= end) return;
    std::vector<double> r;
    double f = At(u, box, &r);
    double lambda = 1e-2;
    while (evals_ + static_cast<int>(n) + 1 <= end && f > 0.0) {
      const auto m = static_cast<Eigen::Index>(r.size());
      const Eigen::Map<const Eigen::VectorXd> r0(r.data(), m);
      Eigen::MatrixXd J(m, static_cast<Eigen::Index>(n));
      for (std::size_t j = 0; j < n; ++j) {
        // A step that changes nothing (within one of the objective's flat steps) is widened.
        for (double hj = h; hj <= 0.25 && evals_ < end; hj *= 4.0) {
          std::vector<double> v = u, rj;
          const double step = u[box.free[j]] + hj <= 1.0 ? hj : -hj;
          v[box.free[j]] += step;
          (void)At(v, box, &rj);
          if (rj.size() != r.size()) return;
          J.col(static_cast<Eigen::Index>(j)) =
              (Eigen::Map<const Eigen::VectorXd>(rj.data(), m) - r0) / step;
          if (J.col(static_cast<Eigen::Index>(j)).squaredNorm() > 0.0) break;
        }
      }
      const Eigen::MatrixXd A = J.transpose() * J;
      const Eigen::VectorXd g = J.transpose() * r0;
      bool improved = false;
      for (int tries = 0; tries < 4 && evals_ < end; ++tries) {
        Eigen::MatrixXd D = A;
        D.diagonal() += lambda * A.diagonal() + Eigen::VectorXd::Constant(D.rows(), 1e-9);
        const Eigen::VectorXd delta = D.ldlt().solve(-g);
        std::vector<double> v = u, rv;
        for (std::size_t j = 0; j < n; ++j) {
          v[box.free[j]] =
              std::clamp(u[box.free[j]] + delta(static_cast<Eigen::Index>(j)), 0.0, 1.0);
        }
        const double fv = At(v, box, &rv);
        if (fv < f && rv.size() == r.size()) {
          u = v;
          r = rv;
          f = fv;
          lambda = std::max(lambda / 3.0, 1e-6);
          improved = true;
          break;
        }
        lambda *= 4.0;
      }
      if (!improved) return;
    }
  }

  // Each free key over its whole range with the others held at the best point: a grid of 9
  // values, then 4 more around the best of them. A scan steps over plateaus and jumps that stop
  // a local search (a confidence below the tracker's threshold loses every tube).
  void Scan(const SubBox& box) {
    for (const std::size_t k : box.free) {
      const std::vector<double> at = box_best_u_;
      const auto try_at = [&](double t) {
        if (evals_ >= limit_) return;
        std::vector<double> u = at;
        u[k] = std::clamp(t, 0.0, 1.0);
        (void)At(u, box);
      };
      for (int i = 0; i <= 8; ++i) try_at(i / 8.0);
      const double centre = box_best_u_[k];
      for (const double d : {-1.0 / 16, 1.0 / 16, -1.0 / 32, 1.0 / 32}) try_at(centre + d);
    }
  }

  // Subplex from the `starts` best distinct points seen (at least 0.1 apart in some key), each
  // with an equal share of `evals`.
  void MultiStart(const SubBox& all, int starts, int evals) {
    std::vector<std::pair<double, std::vector<double>>> seen = seen_;
    std::stable_sort(seen.begin(), seen.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<std::vector<double>> picked;
    for (const auto& [f, u] : seen) {
      if (static_cast<int>(picked.size()) >= starts || !std::isfinite(f)) break;
      const bool apart = std::all_of(picked.begin(), picked.end(), [&](const auto& q) {
        double d = 0.0;
        for (std::size_t i = 0; i < u.size(); ++i) d = std::max(d, std::abs(u[i] - q[i]));
        return d >= 0.1;
      });
      if (apart) picked.push_back(u);
    }
    const int share = picked.empty() ? 0 : evals / static_cast<int>(picked.size());
    for (const std::vector<double>& u : picked) {
      Begin(all, u);
      Local(all, share);
    }
  }

 private:
  std::vector<double> Values(const std::vector<double>& u) const {
    std::vector<double> x(keys_.size());
    for (std::size_t i = 0; i < keys_.size(); ++i) {
      x[i] = keys_[i].lo + std::clamp(u[i], 0.0, 1.0) * (keys_[i].hi - keys_[i].lo);
    }
    return x;
  }

  const std::vector<SearchKey>& keys_;
  const SearchObjective& f_;
  const SearchProgress& progress_;
  const int limit_;
  int evals_ = 0;
  std::vector<double> best_u_;
  double best_f_ = 0.0;
  std::vector<double> box_best_u_;
  double box_best_f_ = 0.0;
  std::vector<std::pair<double, std::vector<double>>> seen_;
  std::exception_ptr error_;
};

std::vector<double> ToUnit(const std::vector<SearchKey>& keys, const std::vector<double>& x) {
  std::vector<double> u(keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    u[i] = std::clamp((x[i] - keys[i].lo) / (keys[i].hi - keys[i].lo), 0.0, 1.0);
  }
  return u;
}

SubBox Keys(const std::vector<SearchKey>& keys, const std::vector<double>& base,
            bool (*pick)(int stage), bool stage0) {
  SubBox b;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (pick(keys[i].stage)) b.free.push_back(i);
  }
  b.base = base;
  b.stage0 = stage0;
  return b;
}

}  // namespace

SearchResult SearchBox(const std::vector<SearchKey>& keys, const SearchObjective& f,
                       const std::vector<double>& start, int max_evals, FitSearch search,
                       const SearchProgress& progress) {
  Search s(keys, f, progress, max_evals);
  const std::vector<double> u0 = ToUnit(keys, start);
  SubBox all = Keys(
      keys, u0, [](int) { return true; }, false);
  if (search == FitSearch::kDirect) {
    all.base.assign(keys.size(), 0.5);
    s.Begin(all, all.base);
    s.Nlopt(NLOPT_GN_DIRECT_L, all, max_evals / 2 - 1, 0.05);
    s.Begin(all, s.best_unit());
    s.Local(all, max_evals - s.evals());
    return s.Result();
  }
  SubBox err = Keys(
      keys, u0, [](int stage) { return stage == 0; }, true);
  SubBox rest = Keys(
      keys, u0, [](int stage) { return stage != 0; }, false);
  std::vector<double> at = u0;
  if (!err.free.empty()) {
    // (1) The box terms on their own part, the others at the start (the bench as given).
    s.Begin(err, u0);
    const int n0 = static_cast<int>(err.free.size());
    const int budget = std::min(max_evals / 3, std::max(max_evals / 6, 40 * n0));
    // A coarse global look first: |Err| can be met with boxes too wide or too narrow.
    s.Nlopt(NLOPT_GN_DIRECT_L, err, budget / 3, 0.05);
    std::vector<std::vector<double>> starts = {u0, s.box_best()};
    const std::size_t corners = std::min<std::size_t>(err.free.size(), 2);
    for (int corner = 0; corner < (1 << corners); ++corner) {
      std::vector<double> c = u0;  // the first two box terms at the corners of the centre half
      for (std::size_t j = 0; j < corners; ++j) c[err.free[j]] = (corner >> j) & 1 ? 0.75 : 0.25;
      starts.push_back(c);
    }
    const int share = budget / 2 / static_cast<int>(starts.size());
    for (const std::vector<double>& u : starts) s.Marquardt(err, u, share);
    s.Local(err, budget - s.evals());
    at = s.box_best();
  }
  if (!rest.free.empty()) {
    // (2) The other keys on the total, the box terms held where (1) put them.
    rest.base = at;
    s.Begin(rest, at);
    s.Scan(rest);
    s.Nlopt(NLOPT_GN_DIRECT_L, rest, (max_evals / 2 - s.evals()) * 2 / 3, 0.05);
    s.Local(rest, max_evals / 2 - s.evals());
  }
  // (3) Every key, from several starts, then from the best.
  s.MultiStart(all, 3, (max_evals - s.evals()) / 2);
  s.Begin(all, s.best_unit());
  s.Local(all, max_evals - s.evals());
  return s.Result();
}

SearchResult RefineInBox(const std::vector<SearchKey>& keys, const SearchObjective& f,
                         const std::vector<double>& start, int max_evals) {
  const SearchProgress none;
  Search s(keys, f, none, max_evals);
  const std::vector<double> u0 = ToUnit(keys, start);
  const SubBox all = Keys(
      keys, u0, [](int) { return true; }, false);
  s.Begin(all, u0);
  s.Local(all, max_evals - 1);
  return s.Result();
}

}  // namespace silbench::experiments
