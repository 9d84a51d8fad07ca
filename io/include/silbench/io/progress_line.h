// A progress line for long runs, on stderr. On a terminal it is one line rewritten in place (a
// carriage return, the text, blanks over what a longer previous text left); elsewhere (a log
// file, CI) a whole line at most every `interval_s` seconds of wall time, the first at once.
// Disabled, it prints nothing. Wall time feeds only this line, never a result.
#pragma once

#include <chrono>
#include <cstddef>

namespace silbench::io {

class ProgressLine {
 public:
  // enabled: print at all; tty: stderr is a terminal (rewrite in place) or not (whole lines).
  explicit ProgressLine(bool enabled, bool tty = true, double interval_s = 30.0);

  // The line's text, printf-style, without "\r" or a newline.
  void Print(const char* format, ...) __attribute__((format(printf, 2, 3)));
  // Closes the line on a terminal (a newline, when something was printed since the last End);
  // a later Print starts a new one.
  void End();
  bool enabled() const { return enabled_; }
  // Wall seconds since the line was made (for rates in its text).
  double elapsed_s() const;

 private:
  bool enabled_;
  bool tty_;
  double interval_s_;
  bool printed_ = false;
  std::size_t last_length_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_ = start_;
};

}  // namespace silbench::io
