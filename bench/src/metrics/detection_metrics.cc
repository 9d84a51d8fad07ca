#include "silbench/bench/metrics/detection_metrics.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <set>

namespace silbench::bench {
namespace {

using perception::Box;
using perception::Detection;

constexpr int kRecallPoints = 101;

// One image's matches of one class at every threshold.
struct ImageMatches {
  std::vector<double> scores;              // kept detections, by score
  std::vector<std::vector<char>> matched;  // [threshold][detection]
  std::vector<std::vector<char>> ignored;  // [threshold][detection]
};

double CrowdIoU(const Box& det, const Box& crowd) {
  const double iw = std::min(det.x1, crowd.x1) - std::max(det.x0, crowd.x0);
  const double ih = std::min(det.y1, crowd.y1) - std::max(det.y0, crowd.y0);
  if (iw <= 0.0 || ih <= 0.0 || det.area() <= 0.0) return 0.0;
  return iw * ih / det.area();
}

// COCOeval.evaluateImg for one image and class (all areas).
ImageMatches MatchImage(const std::vector<const TruthBox*>& truth_in,
                        const std::vector<const Detection*>& dets_in, int max_detections,
                        const std::vector<double>& thresholds) {
  // Truth: real first, then ignored (stable). Detections: by score (stable), at most max.
  std::vector<const TruthBox*> truth = truth_in;
  std::stable_sort(truth.begin(), truth.end(), [](const TruthBox* a, const TruthBox* b) {
    return !(a->ignore || a->crowd) && (b->ignore || b->crowd);
  });
  std::vector<const Detection*> dets = dets_in;
  std::stable_sort(dets.begin(), dets.end(),
                   [](const Detection* a, const Detection* b) { return a->score > b->score; });
  if (static_cast<int>(dets.size()) > max_detections) dets.resize(max_detections);

  const std::size_t nd = dets.size(), ng = truth.size();
  std::vector<std::vector<double>> iou(nd, std::vector<double>(ng, 0.0));
  for (std::size_t d = 0; d < nd; ++d) {
    for (std::size_t g = 0; g < ng; ++g) {
      iou[d][g] = truth[g]->crowd ? CrowdIoU(dets[d]->box, truth[g]->box)
                                  : perception::IoU(dets[d]->box, truth[g]->box);
    }
  }
  ImageMatches m;
  for (const Detection* d : dets) m.scores.push_back(d->score);
  for (const double t : thresholds) {
    std::vector<int> truth_match(ng, -1);
    std::vector<char> matched(nd, 0), ignored(nd, 0);
    for (std::size_t d = 0; d < nd; ++d) {
      double best = std::min(t, 1.0 - 1e-10);
      int match = -1;
      for (std::size_t g = 0; g < ng; ++g) {
        const bool g_ignored = truth[g]->ignore || truth[g]->crowd;
        if (truth_match[g] >= 0 && !truth[g]->crowd) continue;
        // Matched to real truth already: ignored truth (sorted after it) cannot take over.
        if (match >= 0 && !(truth[match]->ignore || truth[match]->crowd) && g_ignored) break;
        if (iou[d][g] < best) continue;
        best = iou[d][g];
        match = static_cast<int>(g);
      }
      if (match < 0) continue;
      matched[d] = 1;
      ignored[d] = truth[match]->ignore || truth[match]->crowd;
      truth_match[match] = static_cast<int>(d);
    }
    m.matched.push_back(std::move(matched));
    m.ignored.push_back(std::move(ignored));
  }
  return m;
}

// COCOeval.accumulate for one class: AP at each threshold and the IoU-0.5 curve.
void Accumulate(const std::vector<ImageMatches>& images, int truths,
                const std::vector<double>& thresholds, ClassDetectionMetrics* out) {
  // All images' kept detections in one list, by score (stable: image order, then rank).
  std::vector<std::pair<std::size_t, std::size_t>> all;  // (image, rank)
  std::vector<double> scores;
  for (std::size_t i = 0; i < images.size(); ++i) {
    for (std::size_t k = 0; k < images[i].scores.size(); ++k) {
      all.emplace_back(i, k);
      scores.push_back(images[i].scores[k]);
    }
  }
  std::vector<std::size_t> order(all.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return scores[a] > scores[b]; });
  out->detections = static_cast<int>(all.size());
  // Without truth only the false positives count (AP stays -1).
  const std::size_t levels = truths > 0 ? thresholds.size() : 1;

  std::vector<double> ap(levels, 0.0);
  for (std::size_t t = 0; t < levels; ++t) {
    std::vector<double> recall, precision;
    double tp = 0.0, fp = 0.0;
    for (const std::size_t o : order) {
      const auto [i, k] = all[o];
      if (images[i].ignored[t][k]) continue;
      (images[i].matched[t][k] ? tp : fp) += 1.0;
      recall.push_back(truths > 0 ? tp / truths : 0.0);
      precision.push_back(tp / (tp + fp + std::numeric_limits<double>::epsilon()));
    }
    if (t == 0) {
      out->curve_recall = recall;
      out->curve_precision = precision;
      out->true_positives = static_cast<int>(tp);
      out->false_positives = static_cast<int>(fp);
    }
    if (truths == 0) return;
    for (std::size_t i = precision.size(); i-- > 1;) {
      precision[i - 1] = std::max(precision[i - 1], precision[i]);
    }
    std::vector<double> at(kRecallPoints, 0.0);
    for (int r = 0; r < kRecallPoints; ++r) {
      const double level = r == kRecallPoints - 1 ? 1.0 : r * (1.0 / (kRecallPoints - 1));
      const auto it = std::lower_bound(recall.begin(), recall.end(), level);
      if (it != recall.end()) at[r] = precision[it - recall.begin()];
    }
    ap[t] = std::accumulate(at.begin(), at.end(), 0.0) / kRecallPoints;
    if (t == 0) out->precision_at_recall = at;
  }
  out->ap50 = ap[0];
  out->ap75 = ap[5];
  out->ap50_95 = std::accumulate(ap.begin(), ap.end(), 0.0) / ap.size();
  const int counted = out->true_positives + out->false_positives;
  out->precision = counted > 0 ? static_cast<double>(out->true_positives) / counted : 0.0;
  out->recall = static_cast<double>(out->true_positives) / truths;
}

}  // namespace

std::vector<double> CocoIouThresholds() {
  std::vector<double> t;
  for (int i = 0; i < 10; ++i) t.push_back(i == 9 ? 0.95 : 0.5 + i * (0.45 / 9));
  return t;
}

DetectionMetrics EvaluateDetections(const std::vector<ImageDetections>& images,
                                    int max_detections) {
  const std::vector<double> thresholds = CocoIouThresholds();
  std::set<int> class_ids;
  for (const ImageDetections& im : images) {
    for (const TruthBox& t : im.truth) class_ids.insert(t.class_id);
    for (const Detection& d : im.detections) class_ids.insert(d.class_id);
  }
  DetectionMetrics out;
  out.images = static_cast<int>(images.size());
  int with_truth = 0, tp = 0, fp = 0;
  double ap50 = 0.0, ap75 = 0.0, ap = 0.0;
  for (const int c : class_ids) {
    ClassDetectionMetrics m;
    m.class_id = c;
    std::vector<ImageMatches> matches;
    for (const ImageDetections& im : images) {
      std::vector<const TruthBox*> truth;
      std::vector<const Detection*> dets;
      for (const TruthBox& t : im.truth) {
        if (t.class_id != c) continue;
        truth.push_back(&t);
        m.truths += !(t.ignore || t.crowd);
      }
      for (const Detection& d : im.detections) {
        if (d.class_id == c) dets.push_back(&d);
      }
      if (truth.empty() && dets.empty()) continue;
      matches.push_back(MatchImage(truth, dets, max_detections, thresholds));
    }
    Accumulate(matches, m.truths, thresholds, &m);
    out.truths += m.truths;
    out.detections += m.detections;
    tp += m.true_positives;
    fp += m.false_positives;
    if (m.truths > 0) {
      ++with_truth;
      ap50 += m.ap50;
      ap75 += m.ap75;
      ap += m.ap50_95;
    }
    out.classes.push_back(std::move(m));
  }
  if (with_truth > 0) {
    out.ap50 = ap50 / with_truth;
    out.ap75 = ap75 / with_truth;
    out.ap50_95 = ap / with_truth;
  }
  out.precision = tp + fp > 0 ? static_cast<double>(tp) / (tp + fp) : 0.0;
  out.recall = out.truths > 0 ? static_cast<double>(tp) / out.truths : 0.0;
  return out;
}

}  // namespace silbench::bench
