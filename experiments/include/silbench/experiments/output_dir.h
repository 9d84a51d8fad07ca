// An output folder that appears complete or not at all: files are written into a staging folder
// beside the target, which is renamed into place by Commit(). Without Commit() (an error, a
// kill) the staging folder is removed by the destructor or left as "<out>.partial-<pid>".
#pragma once

#include <string>

namespace silbench::experiments {

class StagedOutputDir {
 public:
  // Throws InputError (key "--out") when `target` exists and is not an empty folder.
  explicit StagedOutputDir(std::string target);
  ~StagedOutputDir();
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;

  // Full path of a file inside the staging folder.
  std::string Path(const std::string& name) const;
  // Writes `text` to the file `name` inside the staging folder; throws on failure.
  void WriteText(const std::string& name, const std::string& text) const;
  void Commit();

 private:
  std::string target_;
  std::string staging_;
  bool committed_ = false;
};

// Checks that `target` could be used as an output folder, without creating anything.
void CheckOutputDirUsable(const std::string& target);

}  // namespace silbench::experiments
