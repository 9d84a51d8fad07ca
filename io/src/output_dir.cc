#include "silbench/io/output_dir.h"

#include <fcntl.h>
#include <openssl/evp.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "silbench/core/errors.h"

namespace silbench::io {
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
  const fs::path parent = MakeParentFolders(target);
  RemoveStaleStaging(target);
  // The output is staged beside the target and renamed into place: a mount point cannot be
  // replaced, and the parent must take a new folder.
  struct stat st_target {
  }, st_parent{};
  if (::stat(target.c_str(), &st_target) == 0 && ::stat(parent.c_str(), &st_parent) == 0 &&
      st_target.st_dev != st_parent.st_dev) {
    throw InputError("--out", "--out", 0,
                     "'" + target +
                         "' is a mount point; outputs are written beside it and renamed into "
                         "place, so give a new folder inside it");
  }
  const std::string probe = StagingPath(target) + "-check";
  if (::mkdir(probe.c_str(), 0755) != 0 && errno != EEXIST) {
    throw InputError("--out", "--out", 0,
                     "cannot create folders in '" + parent.string() + "': " + std::strerror(errno));
  }
  ::rmdir(probe.c_str());
}

std::filesystem::path MakeParentFolders(const std::string& target) {
  std::error_code ec;
  const fs::path parent = fs::absolute(fs::path(target), ec).lexically_normal().parent_path();
  fs::create_directories(parent, ec);
  if (ec || !fs::is_directory(parent)) {
    throw InputError("--out", "--out", 0,
                     "cannot create the parent folder '" + parent.string() +
                         "': " + (ec ? ec.message() : "a file of that name is in the way"));
  }
  return parent;
}

std::string StagingPath(const std::string& target) {
  fs::path t = fs::absolute(fs::path(target)).lexically_normal();
  if (t.filename().empty()) t = t.parent_path();
  return t.string() + ".partial-" + std::to_string(::getpid());
}

int RemoveStaleStaging(const std::string& target) {
  std::error_code ec;
  fs::path t = fs::absolute(fs::path(target), ec).lexically_normal();
  if (t.filename().empty()) t = t.parent_path();
  const std::string prefix = t.filename().string() + ".partial-";
  int removed = 0;
  for (const auto& e : fs::directory_iterator(t.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid_text = name.substr(prefix.size());
    if (pid_text.empty() || pid_text.size() > 9 ||
        pid_text.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    const long pid = std::stol(pid_text);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive
    std::error_code rm;
    fs::remove_all(e.path(), rm);
    removed += !rm;
  }
  return removed;
}

StagedOutputDir::StagedOutputDir(std::string target) : target_(std::move(target)) {
  CheckOutputDirUsable(target_);
  staging_ = StagingPath(target_);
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

std::string StagedOutputDir::Abandon(const std::string& reason) {
  WriteText("INCOMPLETE", reason + (reason.empty() || reason.back() != '\n' ? "\n" : ""));
  fs::path t = fs::absolute(fs::path(target_)).lexically_normal();
  if (t.filename().empty()) t = t.parent_path();
  const std::string incomplete = t.string() + ".incomplete";
  std::error_code ec;
  fs::remove_all(incomplete, ec);
  fs::rename(staging_, incomplete);
  committed_ = true;
  return incomplete;
}

namespace {

[[noreturn]] void Fail(const std::string& what, const std::string& path) {
  throw std::runtime_error("cannot " + what + " " + path + ": " + std::strerror(errno));
}

}  // namespace

void WriteFileSynced(const std::string& path, const std::string& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) Fail("create", path);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      Fail("write", path);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    Fail("fsync", path);
  }
  if (::close(fd) != 0) Fail("close", path);
}

void FsyncDir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) Fail("open folder", dir);
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) Fail("fsync folder", dir);
}

void FsyncFile(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) Fail("open", path);
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) Fail("fsync", path);
}

std::string TempSuffix() {
  char host[256] = {0};
  if (::gethostname(host, sizeof(host) - 1) != 0) host[0] = 0;
  std::string h;
  for (const char* c = host; *c; ++c)
    h += (std::isalnum(static_cast<unsigned char>(*c)) ? *c : '_');
  return (h.empty() ? "host" : h) + "-" + std::to_string(::getpid());
}

void WriteFileAtomic(const std::string& path, const std::string& bytes) {
  const fs::path p(path);
  const std::string tmp =
      (p.parent_path() / ("." + p.filename().string() + ".tmp-" + TempSuffix())).string();
  WriteFileSynced(tmp, bytes);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    ::unlink(tmp.c_str());
    errno = saved;
    Fail("rename into", path);
  }
  FsyncDir(p.parent_path().empty() ? "." : p.parent_path().string());
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw std::runtime_error("cannot read " + path);
  return ss.str();
}

std::string Sha256Hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &len, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("SHA-256 failed");
  }
  static const char* kHex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < len; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 15];
  }
  return out;
}

std::string XmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

}  // namespace silbench::io
