// io::ProgressLine: on a terminal one line rewritten in place and closed by End; in a log whole
// lines, the first at once and then at most one per interval; disabled, nothing at all.
#include "silbench/io/progress_line.h"

#include <gtest/gtest.h>

#include <string>

namespace silbench::io {
namespace {

TEST(ProgressLineTest, OnATerminalTheLineIsRewrittenAndClosed) {
  ::testing::internal::CaptureStderr();
  ProgressLine line(true, true);
  line.Print("run: %d/%d", 1, 10);
  line.Print("run: %d/%d", 2, 10);
  line.End();
  line.End();  // once
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "\rrun: 1/10   \rrun: 2/10   \n");
}

TEST(ProgressLineTest, ALongerLineIsClearedByTheNextShorterOne) {
  ::testing::internal::CaptureStderr();
  ProgressLine line(true, true);
  line.Print("sweep: 10 cells, about 2 min left");
  line.Print("sweep: done");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "\rsweep: 10 cells, about 2 min left   \rsweep: done" + std::string(22, ' '));
}

TEST(ProgressLineTest, InALogWholeLinesComeAtMostOncePerInterval) {
  ::testing::internal::CaptureStderr();
  ProgressLine line(true, false, 3600.0);
  line.Print("calibrate: %d evaluations", 1);
  line.Print("calibrate: %d evaluations", 2);  // within the hour: left out
  line.End();                                   // nothing to close in a log
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "calibrate: 1 evaluations\n");

  ::testing::internal::CaptureStderr();
  ProgressLine every(true, false, 0.0);
  every.Print("a");
  every.Print("b");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "a\nb\n");
}

TEST(ProgressLineTest, DisabledItPrintsNothing) {
  ::testing::internal::CaptureStderr();
  ProgressLine line(false, true);
  line.Print("x %d", 1);
  line.End();
  EXPECT_FALSE(line.enabled());
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  EXPECT_GE(line.elapsed_s(), 0.0);
}

}  // namespace
}  // namespace silbench::io
