#include "silbench/experiments/jobs/render_job.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "silbench/core/errors.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/png_io.h"
#include "silbench/io/progress_line.h"
#include "silbench/sim/tube_bench_rig.h"

namespace silbench::experiments {
namespace {

std::string FrameName(std::int64_t index, const char* suffix) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "frame_%06lld%s", static_cast<long long>(index), suffix);
  return buf;
}

nlohmann::json FrameJson(const sim::RigFrame& f) {
  const CameraIntrinsics& k = f.sensor.camera.intrinsics;
  nlohmann::json j;
  j["index"] = f.sensor.index;
  j["time_ns"] = f.sensor.t_capture;
  j["exposure_ms"] = f.sensor.exposure_s * 1e3;
  j["gain"] = f.sensor.gain;
  j["width"] = k.width;
  j["height"] = k.height;
  j["fx"] = k.fx;
  j["fy"] = k.fy;
  j["cx"] = k.cx;
  j["cy"] = k.cy;
  nlohmann::json X = nlohmann::json::array();
  const Eigen::Matrix4d M = f.sensor.camera.X_WC.matrix();
  for (int r = 0; r < 4; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 4; ++c) row.push_back(M(r, c));
    X.push_back(row);
  }
  j["X_WC"] = X;
  j["belt_speed_encoder_mps"] = f.sensor.belt_speed_encoder_mps;
  j["belt_speed_true_mps"] = f.truth.belt_speed;
  j["belt_position_m"] = f.truth.belt_position;
  nlohmann::json objects = nlohmann::json::array();
  for (const sim::ObjectTruth& o : f.truth.objects) {
    objects.push_back({{"id", o.id},
                       {"class", o.class_name},
                       {"diameter_m", o.diameter},
                       {"bbox_px", {o.bbox_px[0], o.bbox_px[1], o.bbox_px[2], o.bbox_px[3]}},
                       {"visible_fraction", o.visible_fraction},
                       {"visible_pixels", o.visible_pixels},
                       {"center_W", {o.center_W.x(), o.center_W.y(), o.center_W.z()}}});
  }
  j["objects"] = objects;
  return j;
}

}  // namespace

void RunRenderJob(const bench::TubeBenchConfig& config, const RenderJobOptions& options,
                  std::ostream& log) {
  if (options.frames < 1 || options.frames > 1000000) {
    throw InputError("--frames", "--frames", 0,
                     "must be in [1, 1000000], got " + std::to_string(options.frames));
  }
  io::CheckOutputDirUsable(options.out_dir);
  sim::TubeBenchRig rig(config.rig,
                        config.seed);  // loads assets: InputError before anything is written
  io::StagedOutputDir out(options.out_dir);
  log << "render: " << options.frames << " frames of " << config.rig.camera.width << "x"
      << config.rig.camera.height << " to " << options.out_dir << "\n";
  log.flush();

  std::ostringstream trajectory;
  trajectory << "time_ns,id,x_m,y_m,z_m\n" << std::setprecision(9);
  io::ProgressLine progress(options.progress);
  for (int i = 0; i < options.frames; ++i) {
    const sim::RigFrame f = rig.NextFrame();
    io::WritePngRgb8(out.Path(FrameName(f.sensor.index, "_rgb.png")), f.sensor.rgb);
    io::WritePngGray16(out.Path(FrameName(f.sensor.index, "_depth.png")),
                       io::DepthToMillimetres(f.sensor.depth));
    io::WritePngGray16(out.Path(FrameName(f.sensor.index, "_ids.png")), f.truth.ids);
    out.WriteText(FrameName(f.sensor.index, ".json"), FrameJson(f).dump(2) + "\n");
    for (const sim::TargetPose& p : f.truth.targets) {
      const Eigen::Vector3d c = p.X_WT.translation();
      trajectory << f.sensor.t_capture << ',' << p.id << ',' << c.x() << ',' << c.y() << ','
                 << c.z() << '\n';
    }
    const double wall = progress.elapsed_s();
    progress.Print("render: frame %d/%d  %.1f frames/s", i + 1, options.frames,
                   wall > 0 ? (i + 1) / wall : 0.0);
  }
  progress.End();

  const sim::BenchWorld& world = rig.world();
  std::ostringstream beams;
  beams << "time_ns,beam_id,state\n";
  // Time order across beams, as an oscilloscope shows them (each beam's jitter is its own).
  std::vector<sim::BeamEdge> edges = world.beam_edges();
  std::stable_sort(edges.begin(), edges.end(), [](const sim::BeamEdge& a, const sim::BeamEdge& b) {
    return a.t < b.t || (a.t == b.t && a.beam_id < b.beam_id);
  });
  for (const sim::BeamEdge& e : edges) {
    if (e.t <= world.time()) beams << e.t << ',' << e.beam_id << ',' << (e.high ? 1 : 0) << '\n';
  }
  out.WriteText("beams.csv", beams.str());
  std::ostringstream laser;
  laser << "time_ns,state\n";
  for (const sim::LaserEdge& e : world.laser_edges()) {
    if (e.t <= world.time()) laser << e.t << ',' << (e.high ? 1 : 0) << '\n';
  }
  out.WriteText("laser.csv", laser.str());
  std::ostringstream targets;
  targets
      << "id,diameter_m,height_m,spawn_time_ns,lead_cross_ns,trail_cross_ns,retire_time_ns,fate\n";
  for (const sim::TargetTruth& t : world.targets()) {
    targets << t.id << ',' << t.diameter << ',' << t.height << ',' << t.spawn_time << ','
            << t.lead_cross_time << ',' << t.trail_cross_time << ',' << t.retire_time << ','
            << sim::TargetFateName(t.fate) << '\n';
  }
  out.WriteText("targets.csv", targets.str());
  out.WriteText("trajectory.csv", trajectory.str());

  nlohmann::json run;
  run["scene"] = config.source_file;
  run["seed"] = config.seed;
  run["frames"] = options.frames;
  run["first_frame_time_ns"] = rig.FrameTime(0);
  run["simulated_until_ns"] = world.time();
  run["physics_rate_hz"] = config.rig.world.physics.rate_hz;
  run["renderer"] = rig.RendererDescription();
  out.WriteText("run.json", run.dump(2) + "\n");
  out.Commit();
  log << "wrote " << options.frames << " frames to " << options.out_dir << "\n";
}

}  // namespace silbench::experiments
