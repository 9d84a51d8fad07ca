#include "silbench/experiments/jobs/run_job.h"

#include <cstdio>
#include <filesystem>
#include <ostream>

#include "silbench/experiments/formats/run_formats.h"
#include "silbench/experiments/report/trace_plot.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"

namespace silbench::experiments {
namespace {

// The run as a TrackEval MOTChallenge benchmark "SILBENCH", split "run", one sequence "run":
// mot/gt/SILBENCH-run/run/{gt/gt.txt, seqinfo.ini}, mot/gt/seqmaps/SILBENCH-run.txt and
// mot/trackers/SILBENCH-run/silbench/data/run.txt.
void WriteMotFiles(const bench::BenchRunResult& r, const bench::TubeBenchConfig& config,
                   io::StagedOutputDir* out) {
  namespace fs = std::filesystem;
  for (const char* dir : {"mot/gt/SILBENCH-run/run/gt", "mot/gt/seqmaps",
                          "mot/trackers/SILBENCH-run/silbench/data"}) {
    fs::create_directories(out->Path(dir));
  }
  const std::int64_t length = r.frames.empty() ? 0 : r.frames.back().frame + 1;
  const sim::CameraConfig& cam = config.rig.camera;
  out->WriteText("mot/gt/SILBENCH-run/run/seqinfo.ini",
                 MotSeqinfo("run", cam.fps, length, cam.width, cam.height));
  out->WriteText("mot/gt/SILBENCH-run/run/gt/gt.txt", MotGroundTruthText(r.mot_truth));
  out->WriteText("mot/gt/seqmaps/SILBENCH-run.txt", "name\nrun\n");
  out->WriteText("mot/trackers/SILBENCH-run/silbench/data/run.txt", MotTrackerText(r.mot_tracks));
}

}  // namespace

bench::BenchRunResult RunBenchJob(const bench::TubeBenchConfig& config,
                                  const RunJobOptions& options, std::ostream& log) {
  io::CheckOutputDirUsable(options.out_dir);
  // Loads the assets: an InputError before anything is written.
  { sim::TubeBenchRig probe(config.rig, config.seed); }
  io::StagedOutputDir out(options.out_dir);
  if (options.video) std::filesystem::create_directories(out.Path("video"));

  bench::BenchRunOptions run;
  run.progress = options.progress;
  if (options.video) {
    run.on_frame = [&](const bench::FrameView& v) {
      char name[64];
      std::snprintf(name, sizeof(name), "video/frame_%06lld.png",
                    static_cast<long long>(v.frame->sensor.index));
      io::WritePngRgb8(out.Path(name), AnnotateFrame(v));
    };
  }
  bench::BenchRunResult r;
  try {
    r = bench::RunBench(config, run);
  } catch (const bench::IncompleteRun& e) {
    // What the device put out up to the fault, kept for debugging the client; never scored.
    const bench::BenchRunResult& p = e.partial();
    out.WriteText("detections.csv", DetectionsCsv(p.detections));
    out.WriteText("tracks.csv", TracksCsv(p.tracks));
    out.WriteText("frames.csv", FramesCsv(p.frames));
    out.WriteText("events.csv", EventsCsv(p.triggers, p.pta_track_edges));
    const std::string where =
        out.Abandon(std::string("this run did not finish: ") + e.what() +
                    "\nThe CSVs here hold what the device put out up to that frame; they are "
                    "not scored.\n");
    throw bench::IncompleteRun(
        std::string(e.what()) + "\n(partial outputs, marked incomplete: " + where + ")",
        std::make_shared<bench::BenchRunResult>(p));
  }

  out.WriteText("summary.json", SummaryJson(r, config));
  out.WriteText("targets.csv", TargetsCsv(r));

  out.WriteText("trace.csv", TraceCsv(r, options.trace_rate_hz));

  out.WriteText("tracks.csv", TracksCsv(r.tracks));
  out.WriteText("detections.csv", DetectionsCsv(r.detections));
  out.WriteText("frames.csv", FramesCsv(r.frames));
  out.WriteText("events.csv", EventsCsv(r.triggers, r.pta_track_edges));
  io::WritePngRgb8(out.Path("trace.png"), PlotTrace(r));
  if (r.summary.tracks_scored) WriteMotFiles(r, config, &out);
  out.Commit();
  const bench::RunSummary& s = r.summary;
  log << "Ptrig " << s.triggered << "/" << s.total << " = " << s.ptrig << ", Err mean "
      << s.err_mean_m * 100 << " cm (std " << s.err_std_m * 100 << "), T mean " << s.t_mean_s * 1000
      << " ms, false triggers " << s.false_triggers << ", id switches " << s.id_switches
      << ", frames " << s.frames << " (dropped " << s.frames_dropped << ")\n";
  if (!r.client_wall_ms.empty()) {
    double sum = 0.0;
    for (double v : r.client_wall_ms) sum += v;
    log << r.stack << ": " << sum / static_cast<double>(r.client_wall_ms.size())
        << " ms wall per frame on this host (summary.json external_wall_ms; scored with the "
        << perception::ExternalTimingName(config.pipeline.external.timing) << " device time)\n";
  }
  log << "wrote " << options.out_dir
      << "/summary.json, targets.csv, trace.csv, trace.png, tracks.csv, detections.csv, "
         "frames.csv, events.csv";
  if (s.tracks_scored) {
    log << ", mot/ (TrackEval: MOTA " << s.mota << ", IDF1 " << s.idf1 << ", HOTA " << s.hota
        << ")\n";
  } else {
    log << " (the stack reports no tracks: no tracking scores, no mot/)\n";
  }
  return r;
}

}  // namespace silbench::experiments
