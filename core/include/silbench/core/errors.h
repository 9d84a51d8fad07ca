// Error types shared by all modules.
//  - InputError: bad user input (scene file, asset, CLI value). Names the file, the key and the
//    line (when known) and is reported at the top level with exit code 2.
//  - SILBENCH_THROW_UNLESS: a broken invariant (a bug); throws std::logic_error with the condition.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace silbench {

class InputError : public std::runtime_error {
 public:
  // `line` is 1-based; 0 means unknown (for example a value from --set).
  InputError(std::string file, std::string key, int line, std::string message)
      : std::runtime_error(Format(file, key, line, message)),
        file_(std::move(file)),
        key_(std::move(key)),
        line_(line),
        message_(std::move(message)) {}

  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  int line() const { return line_; }
  const std::string& message() const { return message_; }

 private:
  static std::string Format(const std::string& file, const std::string& key, int line,
                            const std::string& message) {
    std::ostringstream os;
    os << (file.empty() ? "<input>" : file);
    if (line > 0) os << ":" << line;
    os << ": ";
    if (!key.empty() && key != file) os << "key '" << key << "': ";
    os << message;
    return os.str();
  }

  std::string file_;
  std::string key_;
  int line_;
  std::string message_;
};

namespace internal {
[[noreturn]] inline void ThrowInvariant(const char* condition, const char* file, int line,
                                        const std::string& detail) {
  std::ostringstream os;
  os << "SILBench invariant failed: " << condition << " at " << file << ":" << line;
  if (!detail.empty()) os << " (" << detail << ")";
  throw std::logic_error(os.str());
}
}  // namespace internal

}  // namespace silbench

// Throws std::logic_error naming the condition; `detail` is a std::string expression that should
// show the offending values.
#define SILBENCH_THROW_UNLESS(condition, detail)                                    \
  do {                                                                              \
    if (!(condition)) {                                                             \
      ::silbench::internal::ThrowInvariant(#condition, __FILE__, __LINE__, detail); \
    }                                                                               \
  } while (0)
