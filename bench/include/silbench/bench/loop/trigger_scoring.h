// The scorer of the trunk trigger bench (paper 004 §2.3), as the bench's oscilloscope measures:
// per target, its laser pulse (found in a time window around the target's true beam crossing)
// and the PTA pulse of the track associated with it; L1 = v * laser pulse duration, L2 = v * PTA
// pulse duration, Err = |L1 - L2| / 2, T = Err / v, v the encoder speed at the laser's rising
// edge. Per run: Ptrig = triggered / passed, the Err and T statistics over the measured targets,
// the centre offset after the fixed-latency calibration, false triggers and id switches.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "silbench/core/sim_time.h"
#include "silbench/perception/pta_trigger.h"
#include "silbench/sim/tube_bench_rig.h"

namespace silbench::bench {

class TrackTruthAssociator;

struct TargetRecord {
  int id = 0;
  double diameter_m = 0.0;
  bool passed = false;     // crossed the beam plane: counts in the total
  bool triggered = false;  // a PTA trigger of its track fired
  int track_id = -1;       // the track associated with it most often (-1: none)
  int id_switches = 0;
  SimTime laser_rise = -1, laser_fall = -1;
  SimTime pta_rise = -1, pta_fall = -1;
  SimTime trigger_time = -1;
  double v_mps = 0.0;  // encoder speed at the laser's rising edge
  double l1_m = 0.0, l2_m = 0.0, err_m = 0.0, t_s = 0.0;
  double centre_offset_m = 0.0;  // v * ((PTA centre - calibrated latency) - laser centre)
  bool measured = false;         // both pulses found, so L1, L2, Err, T are valid
};

struct RunSummary {
  int triggered = 0;
  int total = 0;
  double ptrig = 0.0;
  double err_mean_m = 0.0, err_std_m = 0.0;
  double t_mean_s = 0.0, t_std_s = 0.0;
  double centre_offset_mean_m = 0.0, centre_offset_std_m = 0.0;
  int measured = 0;  // targets with both pulses (the Err statistics are over these)
  double calibration_latency_s = 0.0;  // fixed latency from the calibration passes
  int calibration_targets = 0;
  int false_triggers = 0;  // PTA triggers of tracks that belong to no target
  int id_switches = 0;
  std::int64_t frames = 0;
  std::int64_t frames_dropped = 0;
  std::uint64_t seed = 0;
  // The tracker against the ground-truth boxes over the processed frames, as TrackEval scores
  // it (metrics/tracking_metrics.h); mot_idsw is CLEAR's ID switch count.
  double mota = 0.0, motp = 0.0, idf1 = 0.0, hota = 0.0, deta = 0.0, assa = 0.0, loca = 0.0;
  int mot_idsw = 0;
  bool tracks_scored = true;  // false for a stack that reports no tracks (events mode)
};

// The trigger scores of a summary by their names in summary.json, a sweep's cells and
// `silbench check`, in summary.json's order: visit(name, value) for each, the counts as
// integers (ptrig, triggered, total, measured, err_mean_m, err_std_m, t_mean_s, t_std_s,
// centre_offset_mean_m, centre_offset_std_m, calibration_latency_s, calibration_targets,
// false_triggers, id_switches, frames, frames_dropped).
template <typename Visit>
void VisitTriggerSummary(const RunSummary& s, Visit&& visit) {
  visit("ptrig", s.ptrig);
  visit("triggered", s.triggered);
  visit("total", s.total);
  visit("measured", s.measured);
  visit("err_mean_m", s.err_mean_m);
  visit("err_std_m", s.err_std_m);
  visit("t_mean_s", s.t_mean_s);
  visit("t_std_s", s.t_std_s);
  visit("centre_offset_mean_m", s.centre_offset_mean_m);
  visit("centre_offset_std_m", s.centre_offset_std_m);
  visit("calibration_latency_s", s.calibration_latency_s);
  visit("calibration_targets", s.calibration_targets);
  visit("false_triggers", s.false_triggers);
  visit("id_switches", s.id_switches);
  visit("frames", s.frames);
  visit("frames_dropped", s.frames_dropped);
}

// The tracking metrics of a summary by their names in summary.json, results.csv and the
// regression gate (mota, motp, idf1, mot_idsw, hota, deta, assa, loca), in that order.
std::vector<std::pair<const char*, double>> TrackingSummaryValues(const RunSummary& s);

struct SignalEdgeRow {
  SimTime t = 0;
  bool high = false;
};

// What the oscilloscope and the device log of one pass recorded.
struct PassSignals {
  std::vector<SignalEdgeRow> laser;  // the laser sensor's output edges
  std::vector<perception::TriggerEvent> triggers;
  std::vector<perception::SignalEdge> pta_track_edges;
  std::vector<std::pair<SimTime, double>> encoder;  // (frame time, encoder speed)
  SimTime end = 0;                                  // simulated until
  std::vector<SignalEdgeRow> pta;  // the combined output (what ScoreTargetsBySignal scores)
};

// Pulses [rise, fall] of a sequence of edges; an open pulse closes at `end`.
std::vector<std::pair<SimTime, SimTime>> Pulses(const std::vector<SignalEdgeRow>& edges,
                                                SimTime end);

// One record per target of the world (ground truth: when each crossed the beam plane), and the
// number of PTA triggers of tracks that belong to no target.
std::vector<TargetRecord> ScoreTargets(const std::vector<sim::TargetTruth>& truth,
                                       const PassSignals& signals,
                                       const TrackTruthAssociator& association,
                                       int* false_triggers);

// The same records for a stack that reports only its digital output and trigger events (an
// external stack in events mode), scored as the oscilloscope sees them: each PTA pulse belongs
// to the target whose laser pulse it overlaps within kSignalWindow and whose centre is nearest;
// a target's PTA pulse runs from its first pulse's rise to its last's fall; each trigger event
// belongs to the target chosen the same way, the first one triggers it, and every other trigger
// (of no target, or a target's second) is a false trigger. track_id stays -1.
inline constexpr SimTime kSignalWindow = kNsPerSecond;
std::vector<TargetRecord> ScoreTargetsBySignal(const std::vector<sim::TargetTruth>& truth,
                                               const PassSignals& signals, int* false_triggers);

// The run's statistics over its records (passed targets count; Err and T over the measured
// ones), and each record's centre offset after removing the calibrated latency.
void Summarise(double calibration_latency_s, std::vector<TargetRecord>* targets,
               RunSummary* summary);

// The mean PTA-minus-laser rising-edge offset (s) of the measured targets, and their number.
std::pair<double, int> CalibratedLatency(const std::vector<TargetRecord>& targets);

}  // namespace silbench::bench
