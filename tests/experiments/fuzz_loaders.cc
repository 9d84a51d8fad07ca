// silbench_fuzz_loaders: a seeded mutation fuzzer of the scene and glTF loaders.
//
//   silbench_fuzz_loaders --source-dir DIR --work DIR [--seed S] [--cases N] [--seconds T]
//
// Mutates the project's scene files (scenes/*.yaml) and glTF assets (assets/*.gltf) line by
// line, token by token and (glTF) node by node of the JSON tree, writes each case to the work
// folder and loads it in this process. A case passes when it loads or is refused with an
// InputError; any other exception, a crash (a sanitizer build reports it), or a case that takes
// longer than 20 s (SIGALRM) is a finding: the case is left in the work folder as
// finding-<n>.<ext> and the exit code is 1. The same seed gives the same cases.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "silbench/bench/scene/scene_loader.h"
#include "silbench/core/errors.h"
#include "silbench/core/random.h"
#include "silbench/sim/render/gltf_asset.h"

namespace fs = std::filesystem;
using silbench::InputError;

namespace {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    state_ += 0x9e3779b97f4a7c15ull;
    return silbench::Mix64(state_);
  }
  std::size_t Below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(Next() % n); }

 private:
  std::uint64_t state_;
};

const char* const kValues[] = {"0",
                               "-1",
                               "1e308",
                               "-1e308",
                               "nan",
                               ".nan",
                               ".inf",
                               "-.inf",
                               "1e-320",
                               "4294967297",
                               "0x10",
                               "\"\"",
                               "[]",
                               "{}",
                               "~",
                               "true",
                               "[1, 2]",
                               "[[[[[]]]]]",
                               "99999999999999999999",
                               "-0",
                               "1.5",
                               "\"a\"",
                               "null"};

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// One text mutation: a value replaced by an extreme one, a line duplicated, deleted, moved or
// re-indented, bytes inserted, the file cut short, or brackets nested deeply.
std::string MutateText(const std::string& text, Rng& rng) {
  std::vector<std::string> lines = Lines(text);
  if (lines.empty()) return text;
  const std::size_t i = rng.Below(lines.size());
  std::string& line = lines[i];
  switch (rng.Below(9)) {
    case 0: {  // a value after ':' or in a list
      const std::size_t colon = line.find(": ");
      if (colon != std::string::npos) {
        std::size_t end = line.find('#', colon);
        line = line.substr(0, colon + 2) + kValues[rng.Below(std::size(kValues))] +
               (end == std::string::npos ? "" : " " + line.substr(end));
      }
      break;
    }
    case 1:
      lines.insert(lines.begin() + static_cast<long>(i), line);
      break;
    case 2:
      lines.erase(lines.begin() + static_cast<long>(i));
      break;
    case 3: {
      const std::size_t j = rng.Below(lines.size());
      std::swap(lines[i], lines[j]);
      break;
    }
    case 4:
      line = std::string(rng.Below(5), ' ') + line;
      break;
    case 5: {
      std::string junk;
      for (std::size_t k = 0, n = 1 + rng.Below(6); k < n; ++k) {
        junk += static_cast<char>(rng.Below(256));
      }
      line.insert(rng.Below(line.size() + 1), junk);
      break;
    }
    case 6:
      return text.substr(0, rng.Below(text.size() + 1));
    case 7: {
      const std::size_t depth = 1 + rng.Below(3000);
      line.insert(rng.Below(line.size() + 1), std::string(depth, rng.Below(2) ? '[' : '{'));
      break;
    }
    default: {  // a digit changed
      for (std::size_t k = 0; k < line.size(); ++k) {
        if (std::isdigit(static_cast<unsigned char>(line[k]))) {
          line[k] = static_cast<char>('0' + rng.Below(10));
          if (rng.Below(3) == 0) line.insert(k, std::to_string(rng.Next() % 100000));
          break;
        }
      }
    }
  }
  return Join(lines);
}

// Every node of a JSON tree, depth first.
void Nodes(nlohmann::json& j, std::vector<nlohmann::json*>* out) {
  out->push_back(&j);
  if (j.is_structured()) {
    for (auto& child : j) Nodes(child, out);
  }
}

// One JSON-tree mutation: a number made extreme or out of range, a member or element removed or
// duplicated, a value's type changed.
std::string MutateJson(const std::string& text, Rng& rng) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return MutateText(text, rng);
  for (std::size_t round = 0, n = 1 + rng.Below(3); round < n; ++round) {
    std::vector<nlohmann::json*> nodes;
    Nodes(j, &nodes);
    nlohmann::json& node = *nodes[rng.Below(nodes.size())];
    const double extremes[] = {-1.0,    0.0, 1e308, -1e308, 1e-320, 4294967296.0, 1099511627776.0,
                               65535.0, 3.5, 1e9};
    switch (rng.Below(6)) {
      case 0:
        if (node.is_number()) node = extremes[rng.Below(std::size(extremes))];
        break;
      case 1:
        if (node.is_number_integer()) node = node.get<std::int64_t>() + 1 + rng.Below(40);
        break;
      case 2:
        if (node.is_object() && !node.empty()) {
          auto it = node.begin();
          std::advance(it, static_cast<long>(rng.Below(node.size())));
          node.erase(it);
        }
        break;
      case 3:
        if (node.is_array() && !node.empty()) node.push_back(node[rng.Below(node.size())]);
        break;
      case 4:
        if (node.is_array() && !node.empty()) node.erase(rng.Below(node.size()));
        break;
      default: {
        const nlohmann::json kinds[] = {
            nullptr, "x", nlohmann::json::array(), nlohmann::json::object(), -7, true};
        if (&node != &j) node = kinds[rng.Below(std::size(kinds))];
      }
    }
  }
  return j.dump(rng.Below(2) ? 1 : -1);
}

volatile sig_atomic_t g_case = 0;

void OnAlarm(int) {
  const char msg[] = "silbench_fuzz_loaders: a case took longer than 20 s (a hang)\n";
  (void)!::write(2, msg, sizeof msg - 1);
  ::_exit(1);
}

}  // namespace

int main(int argc, char** argv) {
  std::string source_dir, work;
  std::uint64_t seed = 1;
  long cases = 200;
  double seconds = 0.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--source-dir")
      source_dir = v;
    else if (a == "--work")
      work = v;
    else if (a == "--seed")
      seed = std::stoull(v);
    else if (a == "--cases")
      cases = std::stol(v);
    else if (a == "--seconds")
      seconds = std::stod(v);
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  if (source_dir.empty() || work.empty()) {
    std::cerr << "usage: silbench_fuzz_loaders --source-dir DIR --work DIR [--seed S] "
                 "[--cases N] [--seconds T]\n";
    return 2;
  }
  fs::remove_all(work);
  fs::create_directories(work + "/assets");
  for (const auto& e : fs::directory_iterator(source_dir + "/assets")) {
    if (e.is_regular_file())
      fs::copy_file(e.path(), work + "/assets/" + e.path().filename().string());
  }
  std::vector<std::string> scenes, assets;
  for (const char* s : {"scenes/tube_bench.yaml", "scenes/litchi_bench.yaml"}) {
    scenes.push_back(source_dir + "/" + s);
  }
  for (const char* a : {"tube.gltf", "belt.gltf", "fruit.gltf", "leaf.gltf"}) assets.push_back(a);
  ::signal(SIGALRM, OnAlarm);
  Rng rng(seed);
  long ran = 0, refused = 0, findings = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long n = 0; n < cases || seconds > 0.0; ++n) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (seconds > 0.0 && elapsed >= seconds) break;
    if (seconds <= 0.0 && n >= cases) break;
    g_case = static_cast<sig_atomic_t>(n);
    const bool gltf = rng.Below(2) == 0;
    std::string path, original;
    if (gltf) {
      const std::string name = assets[rng.Below(assets.size())];
      original = ReadText(work + "/assets/" + name);
      path = work + "/assets/case.gltf";
      std::ofstream(path, std::ios::binary)
          << (rng.Below(4) ? MutateJson(original, rng) : MutateText(original, rng));
    } else {
      const std::string& scene = scenes[rng.Below(scenes.size())];
      std::string text = ReadText(scene);
      for (std::size_t k = 0, m = 1 + rng.Below(3); k < m; ++k) text = MutateText(text, rng);
      path = work + "/case.yaml";
      std::ofstream(path, std::ios::binary) << text;
    }
    ::alarm(20);
    std::string failure;
    try {
      if (gltf) {
        (void)silbench::sim::render::LoadGltfAsset(path);
      } else {
        silbench::bench::SceneLoadOptions o;
        o.assets_dir = work + "/assets";
        if (silbench::bench::SceneBench(path) == silbench::bench::Bench::kLitchi)
          (void)silbench::bench::LoadLitchiScene(path, o);
        else
          (void)silbench::bench::LoadScene(path, o);
      }
    } catch (const InputError& e) {
      ++refused;
      if (e.file().empty()) failure = std::string("an InputError naming no file: ") + e.what();
    } catch (const std::exception& e) {
      failure = std::string("not an InputError: ") + e.what();
    } catch (...) {
      failure = "a non-standard exception";
    }
    ::alarm(0);
    ++ran;
    if (!failure.empty()) {
      const std::string keep =
          work + "/finding-" + std::to_string(findings++) + (gltf ? ".gltf" : ".yaml");
      fs::copy_file(path, keep, fs::copy_options::overwrite_existing);
      std::cerr << "finding: case " << n << " (" << keep << "): " << failure << "\n";
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "silbench_fuzz_loaders: seed %llu, %ld cases in %.1f s (%ld refused with an "
      "InputError, %ld loaded), %ld findings\n",
      static_cast<unsigned long long>(seed), ran, wall, refused, ran - refused, findings);
  return findings == 0 ? 0 : 1;
}
