#include "silbench/bench/loop/trigger_scoring.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "silbench/bench/loop/truth_association.h"
#include "silbench/core/statistics.h"

namespace silbench::bench {
namespace {

struct Stats {
  double mean = 0.0, std = 0.0;  // std: the sample's (over n - 1)
};
Stats MeanStd(const std::vector<double>& v) { return {Mean(v), SampleStd(v)}; }

// The laser pulse that starts within [lead crossing - 2 ms, trail crossing + 20 ms].
void FindLaserPulse(const sim::TargetTruth& gt,
                    const std::vector<std::pair<SimTime, SimTime>>& laser_pulses,
                    TargetRecord* rec) {
  const SimTime lo = gt.lead_cross_time - 2'000'000;
  const SimTime hi =
      (gt.trail_cross_time >= 0 ? gt.trail_cross_time : gt.lead_cross_time) + 20'000'000;
  for (const auto& [rise, fall] : laser_pulses) {
    if (rise >= lo && rise <= hi) {
      rec->laser_rise = rise;
      rec->laser_fall = fall;
      return;
    }
  }
}

// A target's record before its pulses are found: who it is and whether it crossed the beams.
TargetRecord RecordOf(const sim::TargetTruth& gt) {
  TargetRecord rec;
  rec.id = gt.id;
  rec.diameter_m = gt.diameter;
  rec.passed = gt.lead_cross_time >= 0;
  return rec;
}

void Measure(const PassSignals& s, TargetRecord* rec) {
  if (rec->laser_rise >= 0) {
    auto enc = std::upper_bound(s.encoder.begin(), s.encoder.end(),
                                std::make_pair(rec->laser_rise, 1e300));
    rec->v_mps = enc == s.encoder.begin() ? 0.0 : std::prev(enc)->second;
  }
  rec->measured = rec->laser_rise >= 0 && rec->pta_rise >= 0 && rec->v_mps > 0.0;
  if (rec->measured) {
    rec->l1_m = rec->v_mps * SimTimeToSeconds(rec->laser_fall - rec->laser_rise);
    rec->l2_m = rec->v_mps * SimTimeToSeconds(rec->pta_fall - rec->pta_rise);
    rec->err_m = 0.5 * std::abs(rec->l1_m - rec->l2_m);
    rec->t_s = rec->err_m / rec->v_mps;
  }
}

}  // namespace

std::vector<std::pair<SimTime, SimTime>> Pulses(const std::vector<SignalEdgeRow>& edges,
                                                SimTime end) {
  std::vector<std::pair<SimTime, SimTime>> out;
  SimTime rise = -1;
  for (const SignalEdgeRow& e : edges) {
    if (e.high && rise < 0) rise = e.t;
    if (!e.high && rise >= 0) {
      out.emplace_back(rise, e.t);
      rise = -1;
    }
  }
  if (rise >= 0) out.emplace_back(rise, end);
  return out;
}

std::vector<TargetRecord> ScoreTargets(const std::vector<sim::TargetTruth>& truth,
                                       const PassSignals& s,
                                       const TrackTruthAssociator& association,
                                       int* false_triggers) {
  const auto laser_pulses = Pulses(s.laser, s.end);
  std::map<int, std::vector<SignalEdgeRow>> track_edges;
  for (const perception::SignalEdge& e : s.pta_track_edges)
    track_edges[e.track_id].push_back({e.t, e.track_high});
  std::map<int, SimTime> trigger_of_track;
  for (const perception::TriggerEvent& e : s.triggers) trigger_of_track.emplace(e.track_id, e.t);
  std::map<int, int> target_of_track;
  std::vector<TargetRecord> records;
  for (const sim::TargetTruth& gt : truth) {
    TargetRecord rec = RecordOf(gt);
    rec.id_switches = association.IdSwitches(gt.id);
    rec.track_id = association.TrackOf(gt.id);
    if (rec.track_id >= 0) {
      target_of_track[rec.track_id] = gt.id;
      // The target's PTA pulse: its track's first rise to its last fall.
      const auto pulses = Pulses(track_edges[rec.track_id], s.end);
      if (!pulses.empty()) {
        rec.pta_rise = pulses.front().first;
        rec.pta_fall = pulses.back().second;
      }
      auto trig = trigger_of_track.find(rec.track_id);
      if (trig != trigger_of_track.end()) {
        rec.triggered = true;
        rec.trigger_time = trig->second;
      }
    }
    if (rec.passed) FindLaserPulse(gt, laser_pulses, &rec);
    Measure(s, &rec);
    records.push_back(rec);
  }
  *false_triggers = 0;
  for (const perception::TriggerEvent& e : s.triggers) {
    if (!target_of_track.count(e.track_id)) ++*false_triggers;
  }
  return records;
}

namespace {

// The target (index into `records`) whose laser pulse window [rise - kSignalWindow,
// fall + kSignalWindow] overlaps [lo, hi] with the nearest centre; -1 for none.
int NearestTarget(const std::vector<TargetRecord>& records, SimTime lo, SimTime hi) {
  int best = -1;
  SimTime best_distance = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    const TargetRecord& r = records[i];
    if (r.laser_rise < 0) continue;
    if (hi < r.laser_rise - kSignalWindow || lo > r.laser_fall + kSignalWindow) continue;
    const SimTime d = std::abs((lo + hi) / 2 - (r.laser_rise + r.laser_fall) / 2);
    if (best < 0 || d < best_distance) best = static_cast<int>(i), best_distance = d;
  }
  return best;
}

}  // namespace

std::vector<TargetRecord> ScoreTargetsBySignal(const std::vector<sim::TargetTruth>& truth,
                                               const PassSignals& s, int* false_triggers) {
  const auto laser_pulses = Pulses(s.laser, s.end);
  std::vector<TargetRecord> records;
  for (const sim::TargetTruth& gt : truth) {
    TargetRecord rec = RecordOf(gt);
    if (rec.passed) FindLaserPulse(gt, laser_pulses, &rec);
    records.push_back(rec);
  }
  for (const auto& [rise, fall] : Pulses(s.pta, s.end)) {
    const int i = NearestTarget(records, rise, fall);
    if (i < 0) continue;
    TargetRecord& rec = records[static_cast<std::size_t>(i)];
    if (rec.pta_rise < 0) rec.pta_rise = rise;
    rec.pta_fall = fall;
  }
  *false_triggers = 0;
  for (const perception::TriggerEvent& e : s.triggers) {
    const int i = NearestTarget(records, e.t, e.t);
    if (i < 0 || records[static_cast<std::size_t>(i)].triggered) {
      ++*false_triggers;
      continue;
    }
    records[static_cast<std::size_t>(i)].triggered = true;
    records[static_cast<std::size_t>(i)].trigger_time = e.t;
  }
  for (TargetRecord& rec : records) Measure(s, &rec);
  return records;
}

void Summarise(double latency_s, std::vector<TargetRecord>* targets, RunSummary* s) {
  s->calibration_latency_s = latency_s;
  std::vector<double> errs, ts, offsets;
  for (TargetRecord& t : *targets) {
    if (!t.passed) continue;
    ++s->total;
    s->triggered += t.triggered;
    s->id_switches += t.id_switches;
    if (!t.measured) continue;
    ++s->measured;
    const double laser_centre = 0.5 * SimTimeToSeconds(t.laser_rise + t.laser_fall);
    const double pta_centre = 0.5 * SimTimeToSeconds(t.pta_rise + t.pta_fall);
    t.centre_offset_m = t.v_mps * (pta_centre - latency_s - laser_centre);
    errs.push_back(t.err_m);
    ts.push_back(t.t_s);
    offsets.push_back(t.centre_offset_m);
  }
  s->ptrig = s->total > 0 ? static_cast<double>(s->triggered) / s->total : 0.0;
  const Stats e = MeanStd(errs), tt = MeanStd(ts), o = MeanStd(offsets);
  s->err_mean_m = e.mean;
  s->err_std_m = e.std;
  s->t_mean_s = tt.mean;
  s->t_std_s = tt.std;
  s->centre_offset_mean_m = o.mean;
  s->centre_offset_std_m = o.std;
}

std::pair<double, int> CalibratedLatency(const std::vector<TargetRecord>& targets) {
  std::vector<double> offsets;
  for (const TargetRecord& t : targets) {
    if (t.measured) offsets.push_back(SimTimeToSeconds(t.pta_rise - t.laser_rise));
  }
  return {MeanStd(offsets).mean, static_cast<int>(offsets.size())};
}

std::vector<std::pair<const char*, double>> TrackingSummaryValues(const RunSummary& s) {
  return {{"mota", s.mota}, {"motp", s.motp}, {"idf1", s.idf1}, {"mot_idsw", s.mot_idsw},
          {"hota", s.hota}, {"deta", s.deta}, {"assa", s.assa}, {"loca", s.loca}};
}

}  // namespace silbench::bench
