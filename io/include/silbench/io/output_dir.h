// An output folder that appears complete or not at all: files are written into a staging folder
// beside the target, which is renamed into place by Commit(). Without Commit() (an error, a
// kill) the staging folder is removed by the destructor or left as "<out>.partial-<pid>".
#pragma once

#include <filesystem>
#include <string>

namespace silbench::io {

class StagedOutputDir {
 public:
  // Throws InputError (key "--out") when `target` exists and is not an empty folder.
  // Also for CheckOutputDirUsable's other refusals; std::filesystem::filesystem_error when the
  // staging folder cannot be made.
  explicit StagedOutputDir(std::string target);
  ~StagedOutputDir();
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;

  // Full path of a file inside the staging folder.
  std::string Path(const std::string& name) const;
  // Writes `text` to the file `name` inside the staging folder; throws on failure.
  void WriteText(const std::string& name, const std::string& text) const;
  // Renames the staging folder to `target`; std::filesystem::filesystem_error when that fails.
  void Commit();
  // For a run that stopped half-way: writes `reason` to INCOMPLETE in the staging folder and
  // renames it to "<target>.incomplete" (replacing an older one), never to `target`, so nothing
  // reads it as a finished run. Returns that folder's path.
  std::string Abandon(const std::string& reason);

 private:
  std::string target_;
  std::string staging_;
  bool committed_ = false;
};

// Checks that `target` could be used as an output folder before any work starts: empty or
// absent, not a mount point, its parent able to take the staging folder (tried with a folder
// made and removed at once). Creates missing parent folders (MakeParentFolders) and removes what
// killed runs left (RemoveStaleStaging).
// Throws InputError (key --out) saying which is wrong.
void CheckOutputDirUsable(const std::string& target);
// Creates the folders above `target` that do not exist yet (`--out out/run1` in a fresh clone);
// InputError (key --out) when one cannot be made. Returns the parent folder.
std::filesystem::path MakeParentFolders(const std::string& target);
// "<target>.partial-<pid>": this process's staging folder for `target`.
std::string StagingPath(const std::string& target);
// Removes "<target>.partial-<pid>" folders whose process no longer runs on this machine (a
// killed run's staging); returns how many.
// A folder that cannot be removed is skipped.
int RemoveStaleStaging(const std::string& target);

// Durable files. WriteFileSynced writes and fsyncs `path`; WriteFileAtomic writes a temporary
// file beside `path`, fsyncs it, renames it over `path` and fsyncs the folder, so readers see the
// old file or the new one, never a part. Both throw std::runtime_error naming the file.
void WriteFileSynced(const std::string& path, const std::string& bytes);
void WriteFileAtomic(const std::string& path, const std::string& bytes);
// fsync a folder (after a rename in it) or a file; std::runtime_error naming it on failure.
void FsyncDir(const std::string& dir);
void FsyncFile(const std::string& path);
// The whole file; throws std::runtime_error naming it when it cannot be read.
std::string ReadFile(const std::string& path);
// "<host>-<pid>": names temporary files so that processes on several machines sharing a folder
// never collide.
std::string TempSuffix();
// `s` with <, >, & and " escaped, for HTML and XML text and attributes.
std::string XmlEscape(const std::string& s);
// SHA-256 of `bytes` as 64 lower-case hex digits.
std::string Sha256Hex(const std::string& bytes);

}  // namespace silbench::io
