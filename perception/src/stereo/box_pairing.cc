#include "silbench/perception/stereo/box_pairing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "cv_image.h"
#include "silbench/core/config_error.h"

namespace silbench::perception {
namespace {

// The box's whole pixels inside the image.
cv::Rect Pixels(const Box& b, int width, int height) {
  const int x0 = std::max(0, static_cast<int>(std::ceil(b.x0 - 1e-9)));
  const int y0 = std::max(0, static_cast<int>(std::ceil(b.y0 - 1e-9)));
  const int x1 = std::min(width, static_cast<int>(std::floor(b.x1 + 1e-9)));
  const int y1 = std::min(height, static_cast<int>(std::floor(b.y1 + 1e-9)));
  return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

Box BoxOf(const cv::Rect& r) {
  return {double(r.x), double(r.y), double(r.x + r.width), double(r.y + r.height)};
}

struct Match {
  bool found = false;
  cv::Point at;       // top-left of the best match, image pixels
  double score = -1;  // NCC there
  double s_minus = 0, s_plus = 0;
  bool has_minus = false, has_plus = false;
};

// The template `t` searched in `image` within columns [x0, x1) and rows [y0, y1) (clipped).
Match Search(const cv::Mat& image, const cv::Mat& t, int x0, int x1, int y0, int y1) {
  Match m;
  x0 = std::max(0, x0);
  y0 = std::max(0, y0);
  x1 = std::min(image.cols, x1);
  y1 = std::min(image.rows, y1);
  if (x1 - x0 < t.cols || y1 - y0 < t.rows) return m;
  cv::Mat res;
  cv::matchTemplate(image(cv::Rect(x0, y0, x1 - x0, y1 - y0)), t, res, cv::TM_CCOEFF_NORMED);
  double best = 0;
  cv::Point loc;
  cv::minMaxLoc(res, nullptr, &best, nullptr, &loc);
  if (!std::isfinite(best)) return m;
  m.found = true;
  m.at = {x0 + loc.x, y0 + loc.y};
  m.score = best;
  m.has_minus = loc.x > 0;
  m.has_plus = loc.x + 1 < res.cols;
  if (m.has_minus) m.s_minus = res.at<float>(loc.y, loc.x - 1);
  if (m.has_plus) m.s_plus = res.at<float>(loc.y, loc.x + 1);
  return m;
}

std::string Fixed(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

struct Candidate {
  int left = -1, right = -1;
  cv::Rect matched;  // in the right image
  double iou = 0, similarity = 0;
  bool alive = true;
};

// One pairing's grey images, boxes and settings, its steps (the paper's 1-5) and its result.
struct Pairing {
  const cv::Mat& gl;
  const cv::Mat& gr;
  const std::vector<Box>& left_boxes;
  const std::vector<Box>& right_boxes;
  const BoxPairingConfig& c;
  int width, height;
  PairingResult out;

  void Reject(int i, std::string why) { out.rejected.push_back({i, std::move(why)}); }

  // 1-2: same-row search to the left, then the right detection the match overlaps most.
  std::vector<Candidate> FirstMatches() {
    std::vector<Candidate> cands;
    for (int i = 0; i < static_cast<int>(left_boxes.size()); ++i) {
      const cv::Rect l = Pixels(left_boxes[i], width, height);
      if (l.width < c.min_templates_px || l.height < c.min_templates_px) {
        Reject(i, "box too small to match (" + std::to_string(l.width) + " x " +
                      std::to_string(l.height) + " px inside the image)");
        continue;
      }
      const int x0 = c.max_disparity < 0 ? 0 : l.x - c.max_disparity;
      const Match m =
          Search(gr, gl(l), x0, l.x + l.width, l.y - c.row_slack, l.y + l.height + c.row_slack);
      if (!m.found || m.score < c.min_similarity) {
        Reject(i, "no match in the right image (best similarity " + Fixed(m.score) + " < " +
                      Fixed(c.min_similarity) + ")");
        continue;
      }
      Candidate k;
      k.left = i;
      k.matched = {m.at.x, m.at.y, l.width, l.height};
      k.similarity = m.score;
      for (int j = 0; j < static_cast<int>(right_boxes.size()); ++j) {
        const double iou = IoU(BoxOf(k.matched), right_boxes[j]);
        if (iou > k.iou) {
          k.iou = iou;
          k.right = j;
        }
      }
      if (k.right < 0) {
        Reject(i, "no right detection overlaps its match");
        continue;
      }
      if (k.iou < c.min_iou) {
        Reject(i, "overlap " + Fixed(k.iou) + " with right box " + std::to_string(k.right) +
                      " < min_iou " + Fixed(c.min_iou));
        continue;
      }
      cands.push_back(k);
    }
    return cands;
  }

  // A right box claimed twice stays with the better overlap.
  void KeepBetterOverlaps(std::vector<Candidate>* cands) {
    for (Candidate& a : *cands)
      for (Candidate& b : *cands) {
        if (&a == &b || !a.alive || !b.alive || a.right != b.right) continue;
        Candidate& loser = (a.iou > b.iou || (a.iou == b.iou && a.left < b.left)) ? b : a;
        const Candidate& winner = &loser == &a ? b : a;
        loser.alive = false;
        Reject(loser.left, "right box " + std::to_string(loser.right) + " went to left box " +
                               std::to_string(winner.left) + " (better overlap)");
      }
  }

  // 3: order consistency within shared rows; the less similar of a flipped couple goes.
  void DropFlippedOrder(std::vector<Candidate>* cands) {
    for (bool changed = true; changed;) {
      changed = false;
      for (Candidate& a : *cands)
        for (Candidate& b : *cands) {
          if (&a == &b || !a.alive || !b.alive || a.left > b.left) continue;
          const Box& la = left_boxes[a.left];
          const Box& lb = left_boxes[b.left];
          const bool same_rows = std::min(la.y1, lb.y1) > std::max(la.y0, lb.y0);
          const bool flipped =
              (la.cx() < lb.cx()) != (right_boxes[a.right].cx() < right_boxes[b.right].cx());
          if (!same_rows || !flipped) continue;
          Candidate& loser = a.similarity < b.similarity ? a : b;
          const Candidate& other = &loser == &a ? b : a;
          loser.alive = false;
          Reject(loser.left, "left-to-right order differs from left box " +
                                 std::to_string(other.left) + "'s in the right image");
          changed = true;
        }
    }
  }

  // 4-5: the overlap searched back in the left image, to the right of its own x; sub-pixel.
  void CorrectMatches(const std::vector<Candidate>& cands) {
    for (const Candidate& k : cands) {
      if (!k.alive) continue;
      const cv::Rect o = k.matched & Pixels(right_boxes[k.right], width, height);
      if (o.width < c.min_templates_px || o.height < c.min_templates_px) {
        Reject(k.left, "overlap with right box " + std::to_string(k.right) + " too small to match");
        continue;
      }
      const int x1 = c.max_disparity < 0 ? width : o.x + o.width + c.max_disparity;
      const Match m = Search(gl, gr(o), o.x, x1, o.y - c.row_slack, o.y + o.height + c.row_slack);
      if (!m.found || m.score < c.min_similarity) {
        Reject(k.left, "the correction found no match (best similarity " + Fixed(m.score) + ")");
        continue;
      }
      // The correction refines the first match; landing elsewhere (a repeated texture further
      // along the row) is a mismatch, not a refinement.
      const int first = Pixels(left_boxes[k.left], width, height).x - k.matched.x;
      if (std::abs((m.at.x - o.x) - first) > c.max_correction_px) {
        Reject(k.left, "the correction's disparity " + std::to_string(m.at.x - o.x) +
                           " px is off the first match's " + std::to_string(first) +
                           " px by more than max_correction_px " +
                           std::to_string(c.max_correction_px));
        continue;
      }
      const double sub =
          m.has_minus && m.has_plus ? ParabolaVertex(m.s_minus, m.score, m.s_plus) : 0.0;
      BoxPair p;
      p.left = k.left;
      p.right = k.right;
      p.right_region = BoxOf(o);
      p.disparity = m.at.x + sub - o.x;
      p.similarity = m.score;
      p.left_region = {o.x + p.disparity, double(m.at.y), o.x + o.width + p.disparity,
                       double(m.at.y + o.height)};
      out.pairs.push_back(p);
    }
  }
};

}  // namespace

void BoxPairingConfig::Validate() const {
  check::InRange("min_iou", min_iou, 0.0, 1.0);
  check::InRange("min_similarity", min_similarity, -1.0, 1.0);
  check::InRange("row_slack", row_slack, 0, 100);
  if (max_disparity != -1) check::InRange("max_disparity", max_disparity, 1, 100000);
  check::InRange("min_templates_px", min_templates_px, 2, 10000);
  check::InRange("max_correction_px", max_correction_px, 0, 100000);
}

double ParabolaVertex(double s_minus, double s_zero, double s_plus) {
  const double denom = s_minus - 2.0 * s_zero + s_plus;
  if (!(s_zero >= s_minus && s_zero >= s_plus) || !(denom < 0.0)) return 0.0;
  return std::clamp((s_minus - s_plus) / (2.0 * denom), -0.5, 0.5);
}

PairingResult PairBoxes(const ImageRgb8& left, const ImageRgb8& right,
                        const std::vector<Box>& left_boxes, const std::vector<Box>& right_boxes,
                        const BoxPairingConfig& c) {
  RequireValid(c, "BoxPairingConfig");
  const cv::Mat gl = GreyOf(left), gr = GreyOf(right);
  Pairing p{gl, gr, left_boxes, right_boxes, c, gl.cols, gl.rows, {}};
  std::vector<Candidate> cands = p.FirstMatches();
  p.KeepBetterOverlaps(&cands);
  p.DropFlippedOrder(&cands);
  p.CorrectMatches(cands);
  PairingResult& out = p.out;
  std::sort(out.pairs.begin(), out.pairs.end(),
            [](const BoxPair& a, const BoxPair& b) { return a.left < b.left; });
  std::sort(out.rejected.begin(), out.rejected.end(),
            [](const PairingRejection& a, const PairingRejection& b) { return a.left < b.left; });
  return std::move(out);
}

}  // namespace silbench::perception
