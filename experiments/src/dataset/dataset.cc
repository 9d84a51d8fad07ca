// `silbench dataset` (dataset.h): the units run on the worker pool, then the dataset-wide files
// (COCO, data.yaml, MOT seqmaps, manifest) from what the units wrote; and `silbench verify`.
#include "silbench/experiments/dataset/dataset.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "dataset/dataset_internal.h"
#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/experiments/build_info.h"
#include "silbench/experiments/workers/worker_pool.h"
#include "silbench/io/output_dir.h"
#include "silbench/io/progress_line.h"
#include "silbench/sim/physics_engine.h"

namespace silbench::experiments {
namespace {

using namespace dataset_detail;  // NOLINT: this file is the dataset's own

// COCO for one split, from the meta files its units wrote.
json Coco(const Plan& plan, const fs::path& root, int split, const std::vector<json>& units,
          int* image_id, int* annotation_id) {
  json coco;
  coco["info"] = {{"description", "SILBench synthetic dataset"}, {"version", SilbenchVersion()}};
  coco["licenses"] = json::array();
  json cats = json::array();
  for (std::size_t i = 0; i < plan.class_names.size(); ++i) {
    cats.push_back({{"id", i + 1}, {"name", plan.class_names[i]}, {"supercategory", "object"}});
  }
  coco["categories"] = cats;
  coco["images"] = json::array();
  coco["annotations"] = json::array();
  for (const json& u : units) {
    for (const json& im : u["images"]) {
      if (im["split"] != kSplits[split]) continue;
      const json meta = json::parse(
          io::ReadFile((root / "meta" / (im["name"].get<std::string>() + ".json")).string()));
      const int id = ++*image_id;
      coco["images"].push_back({{"id", id},
                                {"file_name", im["name"].get<std::string>() + ".png"},
                                {"width", meta["width"]},
                                {"height", meta["height"]}});
      for (const json& o : meta["objects"]) {
        if (!o.contains("rle")) continue;
        const json& b = o["bbox"];
        coco["annotations"].push_back({{"id", ++*annotation_id},
                                       {"image_id", id},
                                       {"category_id", o["class_id"].get<int>() + 1},
                                       {"bbox", b},
                                       {"area", o["visible_pixels"]},
                                       {"segmentation", o["rle"]},
                                       {"iscrowd", o["status"] == "flagged" ? 1 : 0},
                                       {"visible_fraction", o["visible_fraction"]},
                                       {"flagged", o["status"] == "flagged"}});
      }
    }
  }
  return coco;
}

// Flushes the file system holding `dir` (one syncfs instead of an fsync per file).
void SyncTree(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0 || ::syncfs(fd) != 0) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot sync " + dir.string());
  }
  ::close(fd);
}

void CheckOptions(const DatasetOptions& o) {
  if (o.images < 1 || o.images > 1000000) {
    throw InputError("--images", "--images", 0,
                     "must be in [1, 1000000], got " + std::to_string(o.images));
  }
  if (o.jobs < 0 || o.jobs > 256) {
    throw InputError("--jobs", "--jobs", 0,
                     "must be in [1, 256] (0: one per core), got " + std::to_string(o.jobs));
  }
  if (o.split.size() != 3) throw InputError("--split", "--split", 0, "expected three fractions");
}

void MakeFolders(const fs::path& root, const std::vector<double>& split) {
  fs::create_directories(root / ".work");
  fs::create_directories(root / "meta");
  fs::create_directories(root / "annotations");
  for (int s = 0; s < 3; ++s) {
    if (split[static_cast<std::size_t>(s)] <= 0.0) continue;
    for (const char* kind : {"images", "labels", "masks", "depth"}) {
      fs::create_directories(root / kind / kSplits[s]);
    }
  }
}

// The units on `jobs` long-lived workers; each keeps its GL contexts from unit to unit (a unit's
// bytes depend only on its seed, so which worker took it does not matter). Throws when one
// failed: nothing is written then.
void RunUnits(const DatasetScene& scene, const Plan& plan, int jobs, const DatasetOptions& o,
              const fs::path& root) {
  SharedBlock<std::atomic<std::int64_t>> images;
  const auto wall0 = std::chrono::steady_clock::now();
  WorkerRenderers renderers;  // each worker's own copy, made on first use
  FileTasks tasks;
  tasks.tasks = plan.units;
  tasks.workers = jobs;
  tasks.poll_ms = 20;
  tasks.noun = "unit";
  tasks.file = [&root](int unit) { return (root / WorkFile(unit)).string(); };
  io::ProgressLine progress(o.progress);
  if (progress.enabled()) {
    tasks.on_tick = [&] {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      const double done = static_cast<double>(images->load());
      const double rate = done / std::max(wall, 1e-9);
      if (rate > 0.0) {
        progress.Print("dataset: %.0f/%d images, %.1f images/s, about %.0f s left", done, o.images,
                       rate, (o.images - done) / rate);
      } else {
        progress.Print("dataset: %.0f/%d images, %.1f images/s", done, o.images, rate);
      }
    };
  }
  std::string failure;
  try {
    failure = RunFileTasks(
        tasks, [&](int unit) { RunUnit(scene, plan, unit, root, images.get(), &renderers); });
  } catch (const std::exception& e) {  // the pool itself failed (fork, waitpid)
    throw std::runtime_error(std::string(e.what()) + "; nothing was written to " + o.out_dir);
  }
  progress.End();
  if (!failure.empty()) throw std::runtime_error(failure + "; nothing was written to " + o.out_dir);
}

// What the units wrote, in unit order; the worker time by phase goes to the log.
std::vector<json> GatherUnits(const Plan& plan, const fs::path& root,
                              std::map<std::string, std::string>* files, std::string* renderer,
                              std::ostream& log) {
  // Gather the units in order: file hashes, image lists.
  std::vector<json> units;
  double phase[3] = {0.0, 0.0, 0.0};
  for (int u = 0; u < plan.units; ++u) {
    units.push_back(json::parse(io::ReadFile((root / WorkFile(u)).string())));
    const json& t = units.back()["timing"];
    phase[0] += t.value("setup_s", 0.0);
    phase[1] += t.value("render_s", 0.0);
    phase[2] += t.value("write_s", 0.0);
    for (const auto& [k, v] : units.back()["files"].items()) (*files)[k] = v.get<std::string>();
    if (renderer->empty()) *renderer = units.back().value("renderer", "");
  }
  fs::remove_all(root / ".work");
  const double busy = std::max(1e-9, phase[0] + phase[1] + phase[2]);
  char line[200];
  std::snprintf(line, sizeof line,
                "dataset: worker time %.1f s: scene set-up %.0f%% (%s), simulate + render %.0f%%, "
                "labels + files %.0f%%\n",
                busy, 100 * phase[0] / busy,
                plan.litchi ? "cluster generation and settling" : "rig, GL context, belt start-up",
                100 * phase[1] / busy, 100 * phase[2] / busy);
  log << line;
  return units;
}

// COCO per split, data.yaml and the MOT seqmaps; returns the images per split.
std::array<int, 3> WriteIndexFiles(const Plan& plan, const DatasetOptions& o, const fs::path& root,
                                   const std::vector<json>& units, int* annotations,
                                   std::map<std::string, std::string>* files) {
  UnitFiles top(root);
  int image_id = 0, annotation_id = 0;
  std::array<int, 3> counts{0, 0, 0};
  for (const json& u : units) {
    for (const json& im : u["images"]) {
      for (int s = 0; s < 3; ++s) counts[s] += im["split"] == kSplits[s];
    }
  }
  for (int s = 0; s < 3; ++s) {
    if (o.split[static_cast<std::size_t>(s)] <= 0.0) continue;
    const json coco = Coco(plan, root, s, units, &image_id, &annotation_id);
    top.Bytes(std::string("annotations/instances_") + kSplits[s] + ".json", coco.dump() + "\n");
  }
  std::ostringstream yaml;
  yaml << "# Ultralytics YOLO dataset written by silbench " << SilbenchVersion()
       << ". Paths are relative to this file's folder (no 'path' key).\n";
  yaml << "train: images/train\n";
  // Ultralytics needs a val set: without val images it validates on train (said here).
  if (counts[1] > 0) {
    yaml << "val: images/val\n";
  } else {
    yaml << "val: images/train  # this dataset has no val images (--split)\n";
  }
  if (counts[2] > 0) yaml << "test: images/test\n";
  yaml << "nc: " << plan.class_names.size() << "\nnames:\n";
  for (std::size_t i = 0; i < plan.class_names.size(); ++i)
    yaml << "  " << i << ": " << json(plan.class_names[i]).dump() << "\n";
  top.Bytes("data.yaml", yaml.str());
  if (!plan.litchi) {
    fs::create_directories(root / "mot" / "seqmaps");
    for (int s = 0; s < 3; ++s) {
      std::string map = "name\n";
      for (int u = 0; u < plan.units; ++u) {
        if (plan.unit_split[static_cast<std::size_t>(u)] == s) map += SequenceName(u) + "\n";
      }
      if (map == "name\n") continue;
      top.Bytes(std::string("mot/seqmaps/") + kMotBenchmark + "-" + kSplits[s] + ".txt", map);
    }
  }
  for (const auto& [k, v] : top.files()) (*files)[k] = v;
  *annotations = annotation_id;
  return counts;
}

json Manifest(const DatasetScene& scene, const Plan& plan, const DatasetOptions& o,
              const std::array<int, 3>& counts, const std::string& renderer,
              const std::map<std::string, std::string>& files) {
  // The command that reproduces these bytes (no --out or --jobs: they do not change them).
  std::ostringstream cmd;
  cmd << "silbench dataset " << scene.path << " --images " << o.images << " --split "
      << SplitText(o.split) << " --seed " << scene.seed();
  for (const std::string& s : scene.overrides) cmd << " --set " << s;
  return {{"command", cmd.str()},
          {"scene", scene.path},
          {"scene_sha256", io::Sha256Hex(io::ReadFile(scene.path))},
          {"bench", plan.litchi ? "litchi" : "tube"},
          {"seed", scene.seed()},
          {"images", o.images},
          {"images_per_split", {{"train", counts[0]}, {"val", counts[1]}, {"test", counts[2]}}},
          {"units", plan.units},
          {"classes", plan.class_names},
          {"silbench_version", SilbenchVersion()},
          {"git_commit", BuildGitCommit()},
          {"versions",
           {{"bullet", sim::PhysicsEngineVersion()},
            {"opencv", OpenCvVersion()},
            {"renderer", renderer}}},
          {"files", files}};
}

}  // namespace

DatasetScene LoadDatasetScene(const std::string& path, const std::vector<std::string>& overrides,
                              std::optional<std::uint64_t> seed) {
  DatasetScene s;
  s.path = path;
  s.overrides = overrides;
  bench::SceneLoadOptions load;
  load.overrides = overrides;
  load.seed = seed;
  load.for_dataset = true;
  s.litchi =
      bench::SceneBench(path) == bench::Bench::kLitchi;  // InputError for a file that is no scene
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) throw InputError(path, "", 0, "cannot read the scene file");
  s.text = text.str();
  const fs::path dir = fs::path(path).parent_path();
  s.base_dir = dir.empty() ? "." : dir.string();
  if (s.litchi) {
    s.litchi_config = bench::LoadLitchiSceneFromString(s.text, path, s.base_dir, load);
  } else {
    s.tube = bench::LoadSceneFromString(s.text, path, s.base_dir, load);
  }
  return s;
}

DatasetOutcome RunDataset(const DatasetScene& scene, const DatasetOptions& o, std::ostream& log) {
  CheckOptions(o);
  const Plan plan = MakePlan(scene, o);
  const int jobs = std::min(o.jobs == 0 ? AvailableCores() : o.jobs, plan.units);
  io::StagedOutputDir out(o.out_dir);
  const fs::path root = out.Path("");
  MakeFolders(root, o.split);
  log << "dataset: " << o.images << " images of the " << (plan.litchi ? "litchi" : "tube")
      << " bench in " << plan.units << (plan.litchi ? " cluster" : " sequence")
      << (plan.units == 1 ? "" : "s") << " of up to " << plan.images_per_unit << " ("
      << plan.variants.size() << " per render), split " << SplitText(o.split) << ", " << jobs
      << " worker(s)\n";
  log.flush();
  const auto wall0 = std::chrono::steady_clock::now();
  RunUnits(scene, plan, jobs, o, root);

  std::map<std::string, std::string> files;
  std::string renderer;
  const std::vector<json> units = GatherUnits(plan, root, &files, &renderer, log);
  int annotations = 0;
  const std::array<int, 3> counts = WriteIndexFiles(plan, o, root, units, &annotations, &files);
  out.WriteText("manifest.json", Manifest(scene, plan, o, counts, renderer, files).dump(1) + "\n");
  const auto sync0 = std::chrono::steady_clock::now();
  SyncTree(root);  // every file on disk before the folder appears
  log << "dataset: flushed to disk in "
      << std::chrono::duration<double>(std::chrono::steady_clock::now() - sync0).count() << " s\n";
  out.Commit();
  io::FsyncDir(fs::absolute(fs::path(o.out_dir)).lexically_normal().parent_path().string());

  DatasetOutcome outcome;
  outcome.images = counts[0] + counts[1] + counts[2];
  outcome.units = plan.units;
  outcome.labels = annotations;
  outcome.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return outcome;
}

int VerifyDataset(const std::string& dir, std::ostream& out) {
  const fs::path root(dir);
  json manifest;
  try {
    manifest = json::parse(io::ReadFile((root / "manifest.json").string()));
  } catch (const std::exception& e) {
    throw InputError(dir, "manifest.json", 0, std::string("no readable manifest: ") + e.what());
  }
  if (!manifest.contains("files") || !manifest["files"].is_object()) {
    throw InputError((root / "manifest.json").string(), "files", 0, "missing the file list");
  }
  int bad = 0;
  std::map<std::string, bool> listed;
  for (const auto& [rel, sha] : manifest["files"].items()) {
    listed[rel] = true;
    const fs::path p = root / rel;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      out << "missing: " << rel << "\n";
      ++bad;
      continue;
    }
    if (io::Sha256Hex(io::ReadFile(p.string())) != sha.get<std::string>()) {
      out << "modified: " << rel << "\n";
      ++bad;
    }
  }
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), root).generic_string();
    if (rel == "manifest.json" || listed.count(rel)) continue;
    // Ultralytics caches the labels of a folder L as L.cache beside it (labels/train.cache)
    // when it trains on the dataset: not part of it, and no change to it.
    if (e.path().extension() == ".cache") {
      const fs::path folder = e.path().parent_path() / e.path().stem();
      std::error_code ec;
      if (fs::is_directory(folder, ec) &&
          folder.filename().string().find('.') == std::string::npos &&
          rel.rfind("labels", 0) == 0) {
        out << "ignored: " << rel << " (Ultralytics' label cache)\n";
        continue;
      }
    }
    out << "unexpected: " << rel << "\n";
    ++bad;
  }
  return bad;
}

}  // namespace silbench::experiments
