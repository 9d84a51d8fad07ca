#include "silbench/bench/loop/litchi_scoring.h"

#include <algorithm>
#include <cmath>

#include "silbench/core/statistics.h"

namespace silbench::bench {

std::vector<std::pair<std::string, std::vector<const PickingRecord*>>> ByMethod(
    const std::vector<PickingRecord>& records) {
  std::vector<std::pair<std::string, std::vector<const PickingRecord*>>> out;
  for (const PickingRecord& r : records) {
    const std::string name = perception::PickingMethodName(r.method);
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& m) { return m.first == name; });
    if (it == out.end()) it = out.insert(out.end(), {name, {}});
    it->second.push_back(&r);
  }
  return out;
}

namespace {

double DistanceToPolyline(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& line) {
  double best = line.empty() ? INFINITY : (p - line.front()).norm();
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector3d ab = line[i + 1] - line[i];
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - line[i]).dot(ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (line[i] + t * ab - p).norm());
  }
  return best;
}

}  // namespace

int FaultTolerantCut(const Eigen::Vector3d& p, const Eigen::Vector3d& p_true,
                     const std::vector<Eigen::Vector3d>& main_stem,
                     const PickingScoringConfig& scoring) {
  if (DistanceToPolyline(p, main_stem) <= scoring.r1) return 1;
  const Eigen::Vector3d to = p_true - p;
  if (scoring.second_cut_stroke <= 0.0 || to.norm() <= 0.0) return 0;
  // The shear sampled every 0.25 mm (the distance is then within 0.125 mm of the exact one).
  const Eigen::Vector3d dir = to.normalized();
  const int steps = std::max(1, static_cast<int>(std::ceil(scoring.second_cut_stroke / 2.5e-4)));
  for (int i = 1; i <= steps; ++i) {
    const Eigen::Vector3d q = p + dir * (scoring.second_cut_stroke * i / steps);
    if (DistanceToPolyline(q, main_stem) <= scoring.r1) return 2;
  }
  return 0;
}

std::vector<std::pair<std::string, double>> PickingMethodMetrics(
    const std::vector<const PickingRecord*>& rs) {
  std::vector<double> px, m, rel, rgbd;
  int in1 = 0, in2 = 0, typed = 0, typed_right = 0, first_cut = 0, two_cuts = 0;
  for (const PickingRecord* r : rs) {
    if (r->pred_type) {
      ++typed;
      typed_right += r->pred_type == r->type;
    }
    if (r->found) px.push_back(r->err_px);
    if (r->stereo_matched) {
      m.push_back(r->err_m);
      // Relative to the true point's distance from the left camera.
      rel.push_back(r->err_m / std::max(1e-9, r->true_range_m));
    }
    in1 += r->within_r1;
    in2 += r->within_r2;
    first_cut += r->cut == 1;
    two_cuts += r->cut >= 1;
    if (r->rgbd_found) rgbd.push_back(r->rgbd_err_m);
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, rs.size()));
  return {{"found_rate", static_cast<double>(px.size()) / n},
          {"stereo_matched_rate", static_cast<double>(m.size()) / n},
          {"success_r1", in1 / n},
          {"success_r2", in2 / n},
          // The fault-tolerant cut: picked by the first cut at P, by it or the second one.
          {"picked_first_cut", first_cut / n},
          {"picked_two_cuts", two_cuts / n},
          {"err_px_mean", Mean(px)},
          {"err_px_median", Quantile(px, 0.5)},
          {"err_px_p90", Quantile(px, 0.9)},
          {"err_px_max", Max(px)},
          {"err_m_mean", Mean(m)},
          {"err_m_median", Quantile(m, 0.5)},
          {"err_m_p90", Quantile(m, 0.9)},
          {"err_m_max", Max(m)},
          {"err_m_std", Std(m)},
          {"rel_err_mean", Mean(rel)},
          {"rel_err_max", Max(rel)},
          {"rgbd_found_rate", static_cast<double>(rgbd.size()) / n},
          {"rgbd_err_m_mean", Mean(rgbd)},
          {"rgbd_err_m_median", Quantile(rgbd, 0.5)},
          {"rgbd_err_m_p90", Quantile(rgbd, 0.9)},
          {"rgbd_err_m_max", Max(rgbd)},
          // The methods that classify the scene (normals): how often as the truth (NaN: none).
          {"type_accuracy", typed ? static_cast<double>(typed_right) / typed : NAN}};
}

std::vector<double> LocatedErrors(const std::vector<FruitRecord>& fruits, double lo, double hi) {
  std::vector<double> e;
  for (const FruitRecord& f : fruits)
    if (f.located && f.true_range_m >= lo && f.true_range_m < hi) e.push_back(f.err_m);
  return e;
}

std::vector<std::pair<std::string, double>> FruitMetrics(const FruitLocalisation& l) {
  const std::vector<double> e = LocatedErrors(l.fruits, 0.0, 1e300);
  const double n = static_cast<double>(std::max<std::size_t>(1, l.fruits.size()));
  int visible = 0, visible_located = 0;
  for (const FruitRecord& f : l.fruits) {
    if (f.visible_fraction < 0.5) continue;
    ++visible;
    visible_located += f.located;
  }
  return {
      {"fruit_located_rate", static_cast<double>(e.size()) / n},
      {"fruit_located_rate_visible", static_cast<double>(visible_located) / std::max(1, visible)},
      {"fruit_false_per_cluster", static_cast<double>(l.false_fruits) / std::max(1, l.clusters)},
      {"fruit_err_m_mean", Mean(e)},
      {"fruit_err_m_median", Quantile(e, 0.5)},
      {"fruit_err_m_p90", Quantile(e, 0.9)},
      {"fruit_err_m_max", Max(e)}};
}

PickingOverall SummariseClusters(const std::vector<PickingRecord>& records) {
  PickingOverall o;
  const auto methods = ByMethod(records);
  if (methods.empty()) return o;
  int settled = 0, type_b = 0;
  for (const PickingRecord* r : methods.front().second) {
    ++o.clusters;
    settled += r->settled;
    type_b += r->type == 'B';
  }
  o.settled = o.clusters ? static_cast<double>(settled) / o.clusters : 0.0;
  o.type_b_fraction = o.clusters ? static_cast<double>(type_b) / o.clusters : 0.0;
  return o;
}

int ScoreFruitInstances(const sim::RgbdFrame& f,
                        const std::vector<perception::FruitInstance>& found,
                        const std::vector<TrueFruit>& truth, double radius_offset,
                        std::vector<FruitRecord>* out) {
  struct Candidate {
    double px;
    std::size_t instance, fruit;
  };
  std::vector<Candidate> cands;
  const std::size_t n = truth.size();
  for (std::size_t t = 0; t < n; ++t) {
    const auto uv = f.camera.ProjectWorld(truth[t].centre_W);
    if (!uv) continue;
    for (std::size_t i = 0; i < found.size(); ++i) {
      const double d = (*uv - found[i].centre).norm();
      if (d <= found[i].radius_px) cands.push_back({d, i, t});
    }
  }
  std::stable_sort(cands.begin(), cands.end(),
                   [](const Candidate& a, const Candidate& b) { return a.px < b.px; });
  std::vector<int> of_fruit(n, -1), of_instance(found.size(), -1);
  for (const Candidate& k : cands) {
    if (of_fruit[k.fruit] >= 0 || of_instance[k.instance] >= 0) continue;
    of_fruit[k.fruit] = static_cast<int>(k.instance);
    of_instance[k.instance] = static_cast<int>(k.fruit);
  }
  const Eigen::Vector3d eye = f.camera.X_WC.translation();
  for (std::size_t t = 0; t < n; ++t) {
    FruitRecord r;
    r.cluster = truth[t].cluster;
    r.fruit = truth[t].fruit;
    const Eigen::Vector3d& centre = truth[t].centre_W;
    r.true_x = centre.x();
    r.true_y = centre.y();
    r.true_z = centre.z();
    r.true_range_m = (centre - eye).norm();
    r.visible_fraction = truth[t].visible_fraction;
    if (of_fruit[t] >= 0) {
      const perception::FruitCentre located =
          perception::LocateFruit(f.depth, found[static_cast<std::size_t>(of_fruit[t])],
                                  f.camera.intrinsics, radius_offset);
      if (located.valid) {
        const Eigen::Vector3d p = f.camera.X_WC * located.camera;
        r.located = true;
        r.pred_x = p.x();
        r.pred_y = p.y();
        r.pred_z = p.z();
        r.err_m = (p - centre).norm();
      }
    }
    out->push_back(r);
  }
  return static_cast<int>(std::count(of_instance.begin(), of_instance.end(), -1));
}

}  // namespace silbench::bench
