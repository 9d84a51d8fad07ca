// io::DepthToMillimetres: metres to the uint16 millimetres of depth PNGs, the invalid values
// (0, negative, NaN) to 0 and far ones clamped, never an undefined cast.
#include "silbench/io/png_io.h"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace silbench::io {
namespace {

TEST(PngIoTest, DepthToMillimetresRoundsClampsAndMapsInvalidToZero) {
  DepthImage depth(7, 1, 1);
  depth.data = {0.0f,
                0.0015f,
                1.2344f,
                -1.0f,
                std::numeric_limits<float>::quiet_NaN(),
                std::numeric_limits<float>::infinity(),
                70.0f};
  const Image<std::uint16_t> mm = DepthToMillimetres(depth);
  const std::vector<std::uint16_t> want = {0, 2, 1234, 0, 0, 65535, 65535};
  EXPECT_EQ(mm.data, want);
}

}  // namespace
}  // namespace silbench::io
