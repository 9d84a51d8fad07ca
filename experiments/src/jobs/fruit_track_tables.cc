#include "jobs/fruit_track_tables.h"

#include <cstdio>
#include <sstream>
#include <utility>

namespace silbench::experiments::fruit_track_tables {

namespace {

std::string Percent(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f", 100.0 * v);
  return b;
}

}  // namespace

double Fraction(int part, int whole) { return whole > 0 ? static_cast<double>(part) / whole : 0.0; }

std::string Table3(const FruitTrackResult& r) {
  std::ostringstream o;
  o << "# IDF1 and MOTA against the detection score threshold (layout of the paper's Table 3)\n\n"
    << "ByteTrack and a SORT-like tracker (the same Kalman filter and IoU association, without "
       "ByteTrack's second association of the low-score boxes), over all fruits; DeepSORT is "
       "not emulated. Percent.\n\n"
    << "| score | IDF1-BYTE | IDF1-SORT | MOTA-BYTE | MOTA-SORT | HOTA-BYTE | IDSW-BYTE |\n"
    << "|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const FruitTrackThreshold& t : r.thresholds) {
    char line[200];
    std::snprintf(line, sizeof(line), "| %.2f | %s | %s | %s | %s | %s | %d |\n", t.score,
                  Percent(t.byte.idf1).c_str(), Percent(t.sort.idf1).c_str(),
                  Percent(t.byte.mota).c_str(), Percent(t.sort.mota).c_str(),
                  Percent(t.byte.hota).c_str(), t.byte.counts.idsw);
    o << line;
  }
  return o.str();
}

std::string Table4(const bench::LitchiBenchConfig& config, const FruitTrackResult& r) {
  const perception::ByteTrackConfig& k = config.fruit_track.tracker;
  std::ostringstream o;
  char line[256];
  std::snprintf(line, sizeof(line),
                "# ByteTrack on litchi fruit of different ripeness (layout of the paper's Table "
                "4)\n\nTrack threshold %.2f, buffer %d frames, match threshold %.2f (IoU >= "
                "%.2f), minimum box area %.0f px^2; each class tracked on its own detections. "
                "Percent.\n\n",
                k.track_thresh, k.track_buffer, k.match_thresh, 1.0 - k.match_thresh,
                config.fruit_track.min_box_area);
  o << line << "| | MOTA | MOTP | MT | ML | IDF1 | fruits |\n|---|---:|---:|---:|---:|---:|---:|\n";
  const std::pair<const char*, const bench::TrackingMetrics*> rows[] = {
      {"Ripe litchi", &r.ripe},
      {"Half-mature litchi", &r.half_mature},
      {"All (one tracker)", &r.all}};
  for (const auto& [name, m] : rows) {
    const bench::TrackingCounts& c = m->counts;
    std::snprintf(line, sizeof(line), "| %s | %s | %s | %s | %s | %s | %d |\n", name,
                  Percent(m->mota).c_str(), Percent(m->motp).c_str(),
                  Percent(Fraction(c.mt, c.gt_ids)).c_str(),
                  Percent(Fraction(c.ml, c.gt_ids)).c_str(), Percent(m->idf1).c_str(), c.gt_ids);
    o << line;
  }
  return o.str();
}

std::string ThresholdCsv(const FruitTrackResult& r) {
  std::ostringstream o;
  o << "score,tracker,idf1,mota,motp,hota,idsw,mt,pt,ml,gt_ids,tracker_ids,tp,fn,fp,frag\n";
  char line[256];
  for (const FruitTrackThreshold& t : r.thresholds) {
    for (const auto& [name, m] :
         {std::pair<const char*, const bench::TrackingMetrics*>{"bytetrack", &t.byte},
          {"sort", &t.sort}}) {
      const bench::TrackingCounts& c = m->counts;
      std::snprintf(line, sizeof(line),
                    "%.2f,%s,%.6f,%.6f,%.6f,%.6f,%d,%d,%d,%d,%d,%d,%d,%d,%d,%d\n", t.score, name,
                    m->idf1, m->mota, m->motp, m->hota, c.idsw, c.mt, c.pt, c.ml, c.gt_ids,
                    c.tracker_ids, c.clear_tp, c.clear_fn, c.clear_fp, c.frag);
      o << line;
    }
  }
  return o.str();
}

std::string SequenceCsv(const FruitTrackResult& r) {
  std::ostringstream o;
  o << "sequence,seed,frames,clusters,settled,fruits,ripe,half_mature,detections,mota,idf1,idsw\n";
  for (const FruitTrackSequence& s : r.sequences) {
    const bench::TrackingMetrics m = bench::TrackingMetricsOf({s.byte});
    char line[256];
    std::snprintf(line, sizeof(line), "%d,%llu,%d,%d,%d,%d,%d,%d,%lld,%.6f,%.6f,%d\n", s.sequence,
                  static_cast<unsigned long long>(s.seed), s.frames, s.clusters, s.settled,
                  s.fruits, s.ripe, s.half_mature, s.detections, m.mota, m.idf1, s.byte.idsw);
    o << line;
  }
  return o.str();
}

}  // namespace silbench::experiments::fruit_track_tables
