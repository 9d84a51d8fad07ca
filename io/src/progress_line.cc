#include "silbench/io/progress_line.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <string>

namespace silbench::io {

ProgressLine::ProgressLine(bool enabled, bool tty, double interval_s)
    : enabled_(enabled), tty_(tty), interval_s_(interval_s) {}

void ProgressLine::Print(const char* format, ...) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!tty_ && printed_ && std::chrono::duration<double>(now - last_).count() < interval_s_) {
    return;
  }
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof(buf), format, args);
  va_end(args);
  const std::string text(buf);
  if (tty_) {
    // Blanks over the rest of a longer previous line (at least three, as the lines always had).
    const std::size_t pad =
        std::max<std::size_t>(3, last_length_ > text.size() ? last_length_ - text.size() : 0);
    std::fprintf(stderr, "\r%s%s", text.c_str(), std::string(pad, ' ').c_str());
  } else {
    std::fprintf(stderr, "%s\n", text.c_str());
  }
  std::fflush(stderr);
  last_length_ = text.size();
  last_ = now;
  printed_ = true;
}

double ProgressLine::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressLine::End() {
  if (enabled_ && tty_ && printed_) {
    std::fputs("\n", stderr);
    std::fflush(stderr);
  }
  printed_ = false;
  last_length_ = 0;
}

}  // namespace silbench::io
