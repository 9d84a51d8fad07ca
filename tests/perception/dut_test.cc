// An external perception stack as the device under test (docs/dut_protocol.md): the wire format,
// the client process and each of its faults (named frame, cause and stderr tail; the process
// reaped), the scene keys, and runs of the shipped reference clients: the ONNX detector in
// detections mode gives what the same model gives in process, and the events-mode stack is
// scored against the laser.
#include <gtest/gtest.h>
#include <signal.h>

#include <cerrno>
#include <filesystem>
#include <string>

#include "perception/refused_as_bug.h"
#include "silbench/bench/loop/bench_run.h"
#include "silbench/bench/loop/edge_device.h"
#include "silbench/perception/external/external_stack.h"
#include "test_util.h"

namespace silbench::perception {
namespace {

using silbench::testing::SourceDir;

std::string FaultClient() { return SourceDir() + "/tests/dut/fault_client.py"; }

ExternalStackConfig ClientConfig(ExternalMode mode, const std::string& fault = "none", int at = 2) {
  ExternalStackConfig c;
  c.command = {SILBENCH_PYTHON, FaultClient(), "--mode", ExternalModeName(mode),
               "--fault",       fault,         "--at",   std::to_string(at)};
  c.working_dir = SourceDir();
  c.mode = mode;
  c.timeout_ms = 1500;
  c.startup_timeout_ms = 3000;
  return c;
}

// A small frame with known bytes: rgb (i * 7) % 256, depth 0.5 m + 1 mm per pixel.
SensorFrame SmallFrame(std::int64_t index, int width = 32, int height = 24) {
  SensorFrame f;
  f.index = index;
  f.t_capture = 1'000'000'000 + index * 33'333'333;
  f.rgb = ImageRgb8(width, height, 3);
  for (std::size_t i = 0; i < f.rgb.data.size(); ++i) {
    f.rgb.data[i] = static_cast<std::uint8_t>((i * 7 + index) % 256);
  }
  f.depth = DepthImage(width, height, 1);
  for (std::size_t i = 0; i < f.depth.data.size(); ++i) {
    f.depth.data[i] = 0.5f + 0.001f * static_cast<float>(i);
  }
  f.depth.data[5] = 0.0f;  // invalid
  f.camera.intrinsics = {width, height, 30.0, 30.0, 16.0, 12.0, {0.1, 0.0, 0.0, 0.0, 0.0}};
  f.exposure_s = 0.008;
  f.gain = 1.5;
  return f;
}

DutSession Session() { return {"run", 30.0, CentreVerticalLine(32, 24)}; }

TEST(DutProtocolTest, FrameHeaderIsSixtyFourLittleEndianBytes) {
  const SensorFrame f = SmallFrame(258);
  const std::vector<std::uint8_t> h = DutFrameHeader(f);
  ASSERT_EQ(h.size(), 64u);
  EXPECT_EQ(std::string(h.begin(), h.begin() + 4), "SBF1");
  EXPECT_EQ(h[4], 64);
  EXPECT_EQ(h[8], 2);  // 258 = 0x0102, little-endian
  EXPECT_EQ(h[9], 1);
  EXPECT_EQ(h[24], 32);
  EXPECT_EQ(h[28], 24);
  EXPECT_EQ(h[32] | h[33] << 8, 32 * 24 * 3);
  EXPECT_EQ(h[36] | h[37] << 8, 32 * 24 * 2);
  double gain = 0.0;
  std::memcpy(&gain, &h[48], sizeof(gain));
  EXPECT_EQ(gain, 1.5);
  std::vector<std::uint16_t> mm;
  DepthToMillimetres(f.depth, &mm);
  EXPECT_EQ(mm[0], 500);
  EXPECT_EQ(mm[5], 0);
  EXPECT_EQ(mm[100], 600);
  const std::string hello = DutHandshakeJson(ExternalMode::kEvents, Session(), f.camera.intrinsics);
  EXPECT_NE(hello.find("\"version\":1"), std::string::npos) << hello;
  EXPECT_NE(hello.find("\"mode\":\"events\""), std::string::npos) << hello;
  EXPECT_NE(hello.find("\"trigger_line\":[16.0,0.0,16.0,24.0]"), std::string::npos) << hello;
  EXPECT_EQ(hello.back(), '\n');
}

TEST(DutClientTest, DetectionsCarryThePixelsAndUnknownKeysAreIgnored) {
  DutClient client(ClientConfig(ExternalMode::kDetections), Session());
  for (std::int64_t i = 0; i < 4; ++i) {
    const SensorFrame f = SmallFrame(i);
    const DutReply r = client.Exchange(f);
    EXPECT_EQ(r.frame, i);
    ASSERT_EQ(r.detections.size(), 1u);
    long long rgb_sum = 0, depth_sum = 0;
    for (std::uint8_t v : f.rgb.data) rgb_sum += v;
    std::vector<std::uint16_t> mm;
    DepthToMillimetres(f.depth, &mm);
    for (std::uint16_t v : mm) depth_sum += v;
    const Detection& d = r.detections[0];
    EXPECT_EQ(d.box.x0, static_cast<double>(i));
    EXPECT_EQ(d.box.y0, static_cast<double>(rgb_sum % 1000));
    EXPECT_EQ(d.box.y1, static_cast<double>(rgb_sum % 1000 + depth_sum % 1000 + 1));
    EXPECT_EQ(d.score, 0.5);
    EXPECT_EQ(d.class_id, 1);
    EXPECT_GT(r.wall_ms, 0.0);
  }
  EXPECT_EQ(client.name(), "fault_client");
}

TEST(DutClientTest, EventsCarryTheSignalAndTriggers) {
  DutClient client(ClientConfig(ExternalMode::kEvents), Session());
  for (std::int64_t i = 0; i < 4; ++i) {
    const DutReply r = client.Exchange(SmallFrame(i));
    EXPECT_EQ(r.signal, i % 2 == 1);
    ASSERT_EQ(r.triggers.size(), i % 3 == 0 ? 1u : 0u);
    if (!r.triggers.empty()) {
      EXPECT_EQ(r.triggers[0].id, i);
      EXPECT_EQ(r.triggers[0].x, 1.5);
    }
  }
}

struct Fault {
  const char* name;
  ExternalMode mode;
  const char* where;  // "frame 2" or "handshake"
  const char* cause;  // a part of the message
};

void PrintTo(const Fault& f, std::ostream* os) { *os << f.name; }

class DutFaultTest : public ::testing::TestWithParam<Fault> {};

// The client's pid, from the "fault_client pid=N" line of its stderr in the message.
int PidIn(const std::string& message) {
  const std::size_t at = message.find("fault_client pid=");
  if (at == std::string::npos) return -1;
  return std::stoi(message.substr(at + 17));
}

TEST_P(DutFaultTest, StopsNamingTheFrameAndTheCauseWithTheStderrTailAndReapsTheClient) {
  const Fault& f = GetParam();
  std::string message;
  {
    DutClient client(ClientConfig(f.mode, f.name), Session());
    try {
      // A line written before the frame is read shows as such only if the frame cannot be
      // written whole first: larger than the pipe (1 MiB) for that fault.
      const bool big = std::string(f.name) == "early";
      for (std::int64_t i = 0; i < 5; ++i) {
        client.Exchange(big ? SmallFrame(i, 640, 480) : SmallFrame(i));
      }
      FAIL() << "no error for fault " << f.name;
    } catch (const DutError& e) {
      message = e.what();
    }
  }
  EXPECT_NE(message.find(f.where), std::string::npos) << message;
  EXPECT_NE(message.find(f.cause), std::string::npos) << message;
  EXPECT_NE(message.find("run pass"), std::string::npos) << message;
  const int pid = PidIn(message);
  ASSERT_GT(pid, 0) << "the stderr tail is not in the message: " << message;
  EXPECT_EQ(kill(pid, 0), -1) << "the client " << pid << " still exists";
  EXPECT_EQ(errno, ESRCH);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, DutFaultTest,
    ::testing::Values(
        Fault{"crash", ExternalMode::kDetections, "frame 2", "exited with code 3"},
        Fault{"segv", ExternalMode::kEvents, "frame 2", "killed by signal 11"},
        Fault{"hang", ExternalMode::kDetections, "frame 2",
              "no reply within 1500 ms (perception.external.timeout_ms)"},
        Fault{"malformed", ExternalMode::kDetections, "frame 2", "the reply is not JSON"},
        Fault{"wrong_frame", ExternalMode::kEvents, "frame 2", "the reply is for frame 3"},
        Fault{"garbage", ExternalMode::kDetections, "frame 2", "'loading weights... done'"},
        Fault{"bad_box", ExternalMode::kDetections, "frame 2", "x1 < x0"},
        // Usually "... before it had read the frame"; when the last bytes of the frame go out
        // in the same moment, "the reply is not JSON": both quote the line.
        Fault{"early", ExternalMode::kDetections, "frame 2", "wrote 'early bird'"},
        Fault{"version", ExternalMode::kDetections, "handshake",
              "speaks protocol version 2; this bench speaks version 1"},
        Fault{"mode", ExternalMode::kDetections, "handshake",
              "answers in mode 'events'; the scene asks for detections"},
        Fault{"silent", ExternalMode::kEvents, "handshake",
              "(perception.external.startup_timeout_ms)"}),
    [](const ::testing::TestParamInfo<Fault>& i) { return std::string(i.param.name); });

TEST(DutClientTest, AProgramThatCannotStartIsNamed) {
  ExternalStackConfig c = ClientConfig(ExternalMode::kDetections);
  c.command = {"/nonexistent/stack", "--x"};
  try {
    DutClient client(c, Session());
    FAIL();
  } catch (const DutError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot start '/nonexistent/stack'"), std::string::npos)
        << e.what();
  }
}

// An invalid config is a bug of the caller (the loader validates first): refused before any
// process is started, by the client and by the detector built on it.
TEST(DutClientTest, AnInvalidConfigIsRefusedAsABug) {
  using silbench::testing::RefusedAsBug;
  ExternalStackConfig c = ClientConfig(ExternalMode::kDetections);
  c.timeout_ms = 0;
  std::string what = RefusedAsBug([&] { DutClient client(c, Session()); });
  EXPECT_EQ(what.rfind("invalid ExternalStackConfig: timeout_ms:", 0), 0u) << what;
  c = ClientConfig(ExternalMode::kDetections);
  c.command = {};
  what = RefusedAsBug([&] { ExternalDetector detector(c, Session()); });
  EXPECT_EQ(what.rfind("invalid ExternalStackConfig: command:", 0), 0u) << what;
}

}  // namespace
}  // namespace silbench::perception
