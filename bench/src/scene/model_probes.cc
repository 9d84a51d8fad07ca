#include "model_probes.h"

#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>

namespace silbench::bench {

namespace fs = std::filesystem;

std::string ProbeKey(const char* kind, const perception::OnnxDetectorConfig& c) {
  std::error_code ec;
  const auto size = fs::file_size(c.model, ec);
  if (ec) return {};
  const auto time = fs::last_write_time(c.model, ec);
  if (ec) return {};
  std::string key = std::string(kind) + "|" + c.model + "|" + std::to_string(size) + "|" +
                    std::to_string(time.time_since_epoch().count()) + "|" +
                    std::to_string(c.input_size) + "|" +
                    std::to_string(static_cast<int>(c.resize)) + "|" +
                    std::to_string(static_cast<int>(c.layout)) + "|";
  for (const int k : c.classes) key += std::to_string(k) + ",";
  return key;
}

namespace {

std::mutex probes_mutex;
std::set<std::string>& Probes() {
  static std::set<std::string> passed;
  return passed;
}

}  // namespace

bool ProbePassed(const std::string& key) {
  const std::lock_guard<std::mutex> lock(probes_mutex);
  return !key.empty() && Probes().count(key) > 0;
}

void RememberProbe(const std::string& key) {
  const std::lock_guard<std::mutex> lock(probes_mutex);
  if (!key.empty()) Probes().insert(key);
}

}  // namespace silbench::bench
