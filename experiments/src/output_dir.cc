#include "silbench/experiments/output_dir.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "silbench/core/errors.h"

namespace silbench::experiments {
namespace fs = std::filesystem;

void CheckOutputDirUsable(const std::string& target) {
  if (target.empty()) throw InputError("--out", "--out", 0, "the output folder must be given");
  std::error_code ec;
  if (fs::exists(target, ec)) {
    if (!fs::is_directory(target, ec)) {
      throw InputError("--out", "--out", 0, "'" + target + "' exists and is not a folder");
    }
    if (!fs::is_empty(target, ec)) {
      throw InputError(
          "--out", "--out", 0,
          "'" + target + "' exists and is not empty; choose a new folder or remove it");
    }
  }
  const fs::path parent = fs::absolute(fs::path(target), ec).parent_path();
  if (!fs::is_directory(parent, ec)) {
    throw InputError("--out", "--out", 0, "parent folder '" + parent.string() + "' does not exist");
  }
}

StagedOutputDir::StagedOutputDir(std::string target) : target_(std::move(target)) {
  CheckOutputDirUsable(target_);
  fs::path t = fs::absolute(fs::path(target_)).lexically_normal();
  if (t.filename().empty()) t = t.parent_path();
  staging_ = t.string() + ".partial-" + std::to_string(::getpid());
  std::error_code ec;
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_);
}

StagedOutputDir::~StagedOutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

std::string StagedOutputDir::Path(const std::string& name) const {
  return (fs::path(staging_) / name).string();
}

void StagedOutputDir::WriteText(const std::string& name, const std::string& text) const {
  const std::string path = Path(name);
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.flush();
  if (!out) throw std::runtime_error("cannot write " + path);
}

void StagedOutputDir::Commit() {
  std::error_code ec;
  if (fs::exists(target_, ec)) fs::remove(target_, ec);  // an empty folder (checked)
  fs::rename(staging_, target_);
  committed_ = true;
}

}  // namespace silbench::experiments
