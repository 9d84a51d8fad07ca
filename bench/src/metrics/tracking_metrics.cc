#include "silbench/bench/metrics/tracking_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "silbench/perception/linear_assignment.h"

namespace silbench::bench {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kMatchIoU = 0.5;

using Matrix = std::vector<std::vector<double>>;

double Alpha(int a) { return 0.05 + a * 0.05; }  // numpy's arange(0.05, 0.99, 0.05)

// The (row, column) pairs of a maximum-total assignment of a rows x cols score matrix (scores
// >= 0): scipy's linear_sum_assignment(-score) on the matrix padded to a square with zeros.
std::vector<std::pair<int, int>> MaxAssignment(const Matrix& score, int rows, int cols) {
  const int n = std::max(rows, cols);
  std::vector<std::pair<int, int>> pairs;
  if (rows == 0 || cols == 0) return pairs;
  Matrix cost(n, std::vector<double>(n, 0.0));
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) cost[r][c] = -score[r][c];
  }
  const std::vector<int> col_of = perception::HungarianSquare(cost);
  for (int r = 0; r < rows; ++r) {
    if (col_of[r] < cols) pairs.emplace_back(r, col_of[r]);
  }
  return pairs;
}

Matrix Similarity(const std::vector<MotBox>& truth, const std::vector<MotBox>& tracks) {
  Matrix s(truth.size(), std::vector<double>(tracks.size(), 0.0));
  for (std::size_t g = 0; g < truth.size(); ++g) {
    for (std::size_t t = 0; t < tracks.size(); ++t)
      s[g][t] = perception::IoU(truth[g].box, tracks[t].box);
  }
  return s;
}

// One timestep after the distractor preprocessing, ids relabelled 0..n-1 over the sequence.
struct Step {
  std::vector<int> gt, tr;
  Matrix sim;  // gt x tr
};

std::vector<Step> Preprocess(const MotSequence& sequence, int* gt_ids, int* tracker_ids) {
  std::map<int, int> gt_index, tr_index;
  std::vector<Step> steps;
  for (const MotFrame& f : sequence) {
    const Matrix sim = Similarity(f.truth, f.tracks);
    std::vector<char> drop_track(f.tracks.size(), 0);
    Matrix scores = sim;
    for (auto& row : scores) {
      for (double& v : row) v = v < kMatchIoU - kEps ? 0.0 : v;
    }
    const int rows = static_cast<int>(f.truth.size()), cols = static_cast<int>(f.tracks.size());
    for (const auto& [g, t] : MaxAssignment(scores, rows, cols)) {
      if (scores[g][t] > kEps && f.truth[g].distractor) drop_track[t] = 1;
    }
    Step s;
    std::vector<int> keep_g, keep_t;
    for (int g = 0; g < rows; ++g) {
      if (f.truth[g].distractor) continue;
      keep_g.push_back(g);
      s.gt.push_back(
          gt_index.emplace(f.truth[g].id, static_cast<int>(gt_index.size())).first->second);
    }
    for (int t = 0; t < cols; ++t) {
      if (drop_track[t]) continue;
      keep_t.push_back(t);
      s.tr.push_back(
          tr_index.emplace(f.tracks[t].id, static_cast<int>(tr_index.size())).first->second);
    }
    s.sim.assign(keep_g.size(), std::vector<double>(keep_t.size(), 0.0));
    for (std::size_t i = 0; i < keep_g.size(); ++i) {
      for (std::size_t j = 0; j < keep_t.size(); ++j) s.sim[i][j] = sim[keep_g[i]][keep_t[j]];
    }
    steps.push_back(std::move(s));
  }
  *gt_ids = static_cast<int>(gt_index.size());
  *tracker_ids = static_cast<int>(tr_index.size());
  return steps;
}

void CountClear(const std::vector<Step>& steps, int num_gt, TrackingCounts* c) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> gt_count(num_gt, 0.0), gt_matched(num_gt, 0.0), frag(num_gt, 0.0);
  std::vector<double> prev_id(num_gt, nan), prev_step_id(num_gt, nan);
  for (const Step& s : steps) {
    const int ng = static_cast<int>(s.gt.size()), nt = static_cast<int>(s.tr.size());
    if (ng == 0) {
      c->clear_fp += nt;
      continue;
    }
    if (nt == 0) {
      c->clear_fn += ng;
      for (const int g : s.gt) gt_count[g] += 1;
      continue;
    }
    Matrix score(ng, std::vector<double>(nt, 0.0));
    for (int i = 0; i < ng; ++i) {
      for (int j = 0; j < nt; ++j) {
        const bool continues = prev_step_id[s.gt[i]] == s.tr[j];
        score[i][j] = s.sim[i][j] < kMatchIoU - kEps ? 0.0 : 1000.0 * continues + s.sim[i][j];
      }
    }
    std::vector<std::pair<int, int>> matches;
    for (const auto& [i, j] : MaxAssignment(score, ng, nt)) {
      if (score[i][j] > kEps) matches.emplace_back(i, j);
    }
    for (const auto& [i, j] : matches) {
      const double before = prev_id[s.gt[i]];
      if (!std::isnan(before) && before != s.tr[j]) ++c->idsw;
    }
    for (const int g : s.gt) gt_count[g] += 1;
    std::vector<char> previously(num_gt);
    for (int g = 0; g < num_gt; ++g) previously[g] = !std::isnan(prev_step_id[g]);
    std::fill(prev_step_id.begin(), prev_step_id.end(), nan);
    for (const auto& [i, j] : matches) {
      gt_matched[s.gt[i]] += 1;
      prev_id[s.gt[i]] = s.tr[j];
      prev_step_id[s.gt[i]] = s.tr[j];
      c->motp_sum += s.sim[i][j];
    }
    for (int g = 0; g < num_gt; ++g) frag[g] += !previously[g] && !std::isnan(prev_step_id[g]);
    const int m = static_cast<int>(matches.size());
    c->clear_tp += m;
    c->clear_fn += ng - m;
    c->clear_fp += nt - m;
  }
  for (int g = 0; g < num_gt; ++g) {
    if (gt_count[g] <= 0) continue;
    const double ratio = gt_matched[g] / gt_count[g];
    if (ratio > 0.8) {
      ++c->mt;
    } else if (ratio >= 0.2) {
      ++c->pt;
    }
  }
  c->ml = num_gt - c->mt - c->pt;
  for (int g = 0; g < num_gt; ++g) c->frag += frag[g] > 0 ? static_cast<int>(frag[g]) - 1 : 0;
}

void CountIdentity(const std::vector<Step>& steps, int num_gt, int num_tr, TrackingCounts* c) {
  Matrix potential(num_gt, std::vector<double>(num_tr, 0.0));
  for (const Step& s : steps) {
    for (std::size_t i = 0; i < s.gt.size(); ++i) {
      for (std::size_t j = 0; j < s.tr.size(); ++j) {
        if (s.sim[i][j] >= kMatchIoU) potential[s.gt[i]][s.tr[j]] += 1.0;
      }
    }
  }
  double idtp = 0.0;
  for (const auto& [g, t] : MaxAssignment(potential, num_gt, num_tr)) idtp += potential[g][t];
  c->idtp = static_cast<int>(idtp);
  c->idfn = c->gt_dets - c->idtp;
  c->idfp = c->tracker_dets - c->idtp;
}

void CountHota(const std::vector<Step>& steps, int num_gt, int num_tr, TrackingCounts* c) {
  Matrix potential(num_gt, std::vector<double>(num_tr, 0.0));
  std::vector<double> gt_count(num_gt, 0.0), tr_count(num_tr, 0.0);
  for (const Step& s : steps) {
    const std::size_t ng = s.gt.size(), nt = s.tr.size();
    std::vector<double> row_sum(ng, 0.0), col_sum(nt, 0.0);
    for (std::size_t i = 0; i < ng; ++i) {
      for (std::size_t j = 0; j < nt; ++j) row_sum[i] += s.sim[i][j], col_sum[j] += s.sim[i][j];
    }
    for (std::size_t i = 0; i < ng; ++i) {
      for (std::size_t j = 0; j < nt; ++j) {
        const double denom = col_sum[j] + row_sum[i] - s.sim[i][j];
        if (denom > 0.0) potential[s.gt[i]][s.tr[j]] += s.sim[i][j] / denom;
      }
    }
    for (const int g : s.gt) gt_count[g] += 1;
    for (const int t : s.tr) tr_count[t] += 1;
  }
  Matrix alignment(num_gt, std::vector<double>(num_tr, 0.0));
  for (int g = 0; g < num_gt; ++g) {
    for (int t = 0; t < num_tr; ++t) {
      alignment[g][t] = potential[g][t] / (gt_count[g] + tr_count[t] - potential[g][t]);
    }
  }
  std::vector<Matrix> matches(kHotaAlphas, Matrix(num_gt, std::vector<double>(num_tr, 0.0)));
  for (const Step& s : steps) {
    const int ng = static_cast<int>(s.gt.size()), nt = static_cast<int>(s.tr.size());
    if (ng == 0 || nt == 0) {
      for (int a = 0; a < kHotaAlphas; ++a) c->hota_fp[a] += nt, c->hota_fn[a] += ng;
      continue;
    }
    Matrix score(ng, std::vector<double>(nt, 0.0));
    for (int i = 0; i < ng; ++i) {
      for (int j = 0; j < nt; ++j) score[i][j] = alignment[s.gt[i]][s.tr[j]] * s.sim[i][j];
    }
    const std::vector<std::pair<int, int>> pairs = MaxAssignment(score, ng, nt);
    for (int a = 0; a < kHotaAlphas; ++a) {
      int m = 0;
      for (const auto& [i, j] : pairs) {
        if (s.sim[i][j] < Alpha(a)) continue;
        ++m;
        c->loca_sum[a] += s.sim[i][j];
        matches[a][s.gt[i]][s.tr[j]] += 1.0;
      }
      c->hota_tp[a] += m;
      c->hota_fn[a] += ng - m;
      c->hota_fp[a] += nt - m;
    }
  }
  for (int a = 0; a < kHotaAlphas; ++a) {
    for (int g = 0; g < num_gt; ++g) {
      for (int t = 0; t < num_tr; ++t) {
        const double m = matches[a][g][t];
        if (m <= 0.0) continue;
        c->assa_sum[a] += m * m / std::max(1.0, gt_count[g] + tr_count[t] - m);
        c->assre_sum[a] += m * m / std::max(1.0, gt_count[g]);
        c->asspr_sum[a] += m * m / std::max(1.0, tr_count[t]);
      }
    }
  }
}

}  // namespace

void DistractorThresholds::Validate() const {
  check::InRange("min_visible_fraction", min_visible_fraction, 0.0, 1.0);
  check::InRange("min_visible_pixels", min_visible_pixels, 1, 1 << 24);
}

MotSequence MotSequenceOf(const MotFrameBoxes& truth, const MotFrameBoxes& tracks) {
  std::map<std::int64_t, MotFrame> frames;
  for (const auto& [f, boxes] : truth) frames[f].truth = boxes;
  for (const auto& [f, boxes] : tracks) frames[f].tracks = boxes;
  MotSequence seq;
  seq.reserve(frames.size());
  for (auto& [f, frame] : frames) seq.push_back(std::move(frame));
  return seq;
}

TrackingCounts CountTracking(const MotSequence& sequence) {
  TrackingCounts c;
  c.frames = static_cast<int>(sequence.size());
  const std::vector<Step> steps = Preprocess(sequence, &c.gt_ids, &c.tracker_ids);
  for (const Step& s : steps) {
    c.gt_dets += static_cast<int>(s.gt.size());
    c.tracker_dets += static_cast<int>(s.tr.size());
  }
  if (c.tracker_dets == 0 || c.gt_dets == 0) {  // TrackEval's early returns
    c.clear_fn = c.idfn = c.gt_dets;
    c.clear_fp = c.idfp = c.tracker_dets;
    c.ml = c.gt_ids;
    c.hota_fn.fill(c.gt_dets);
    c.hota_fp.fill(c.tracker_dets);
    return c;
  }
  CountClear(steps, c.gt_ids, &c);
  CountIdentity(steps, c.gt_ids, c.tracker_ids, &c);
  CountHota(steps, c.gt_ids, c.tracker_ids, &c);
  return c;
}

TrackingMetrics TrackingMetricsOf(const std::vector<TrackingCounts>& sequences) {
  TrackingMetrics m;
  TrackingCounts& t = m.counts;
  for (const TrackingCounts& s : sequences) {
    t.frames += s.frames;
    t.gt_dets += s.gt_dets, t.tracker_dets += s.tracker_dets;
    t.gt_ids += s.gt_ids, t.tracker_ids += s.tracker_ids;
    t.clear_tp += s.clear_tp, t.clear_fn += s.clear_fn, t.clear_fp += s.clear_fp;
    t.idsw += s.idsw, t.mt += s.mt, t.pt += s.pt, t.ml += s.ml, t.frag += s.frag;
    t.motp_sum += s.motp_sum;
    t.idtp += s.idtp, t.idfn += s.idfn, t.idfp += s.idfp;
    for (int a = 0; a < kHotaAlphas; ++a) {
      t.hota_tp[a] += s.hota_tp[a], t.hota_fn[a] += s.hota_fn[a], t.hota_fp[a] += s.hota_fp[a];
      t.loca_sum[a] += s.loca_sum[a];
      t.assa_sum[a] += s.assa_sum[a], t.assre_sum[a] += s.assre_sum[a];
      t.asspr_sum[a] += s.asspr_sum[a];
    }
  }
  const double gt = std::max(1.0, 1.0 * t.clear_tp + t.clear_fn);
  m.mota = (t.clear_tp - t.clear_fp - t.idsw) / gt;
  m.moda = (t.clear_tp - t.clear_fp) / gt;
  m.motp = t.motp_sum / std::max(1.0, 1.0 * t.clear_tp);
  m.clear_recall = t.clear_tp / gt;
  m.clear_precision = t.clear_tp / std::max(1.0, 1.0 * t.clear_tp + t.clear_fp);
  m.idr = t.idtp / std::max(1.0, 1.0 * t.idtp + t.idfn);
  m.idp = t.idtp / std::max(1.0, 1.0 * t.idtp + t.idfp);
  m.idf1 = t.idtp / std::max(1.0, t.idtp + 0.5 * t.idfp + 0.5 * t.idfn);
  for (int a = 0; a < kHotaAlphas; ++a) {
    const double tp = t.hota_tp[a], fn = t.hota_fn[a], fp = t.hota_fp[a];
    const double deta = tp / std::max(1.0, tp + fn + fp);
    const double assa = t.assa_sum[a] / std::max(1.0, tp);
    m.deta += deta / kHotaAlphas;
    m.assa += assa / kHotaAlphas;
    m.hota += std::sqrt(deta * assa) / kHotaAlphas;
    m.detre += tp / std::max(1.0, tp + fn) / kHotaAlphas;
    m.detpr += tp / std::max(1.0, tp + fp) / kHotaAlphas;
    m.assre += t.assre_sum[a] / std::max(1.0, tp) / kHotaAlphas;
    m.asspr += t.asspr_sum[a] / std::max(1.0, tp) / kHotaAlphas;
    m.loca += std::max(1e-10, t.loca_sum[a]) / std::max(1e-10, tp) / kHotaAlphas;
  }
  return m;
}

}  // namespace silbench::bench
