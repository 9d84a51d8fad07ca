#include "silbench/bench/loop/truth_association.h"

#include "silbench/perception/linear_assignment.h"

namespace silbench::bench {

void TrackTruthAssociator::Observe(const sim::FrameTruth& truth,
                                   const std::vector<perception::Track>& tracks) {
  std::vector<std::vector<double>> cost;
  std::vector<int> target_ids;
  for (const sim::ObjectTruth& o : truth.objects) {
    const perception::Box g{o.bbox_px[0], o.bbox_px[1], o.bbox_px[2], o.bbox_px[3]};
    std::vector<double> row;
    for (const perception::Track& tr : tracks)
      row.push_back(1.0 - perception::IoU(g, tr.kalman_box));
    cost.push_back(row);
    target_ids.push_back(o.id);
  }
  const perception::Assignment a =
      perception::SolveAssignment(cost, static_cast<int>(tracks.size()), 0.5);
  for (const auto& [gi, ti] : a.matches) {
    const int target = target_ids[static_cast<std::size_t>(gi)];
    const int track = tracks[static_cast<std::size_t>(ti)].id;
    ++frames_matched_[target][track];
    auto it = last_track_.find(target);
    if (it != last_track_.end() && it->second != track) ++switches_[target];
    last_track_[target] = track;
  }
}

int TrackTruthAssociator::TrackOf(int target_id) const {
  auto it = frames_matched_.find(target_id);
  if (it == frames_matched_.end()) return -1;
  int best = 0, track = -1;
  for (const auto& [tid, n] : it->second) {
    if (n > best) {
      best = n;
      track = tid;
    }
  }
  return track;
}

int TrackTruthAssociator::IdSwitches(int target_id) const {
  auto it = switches_.find(target_id);
  return it == switches_.end() ? 0 : it->second;
}

}  // namespace silbench::bench
