// A device-under-test client that answers at once (docs/dut_protocol.md): it reads the
// handshake and every frame's bytes and replies with no detections. What silbench_bench_dut
// measures with it is the protocol's own cost per frame. Plain POSIX, no SILBench code.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

bool ReadExactly(void* p, std::size_t n) {
  auto* c = static_cast<char*>(p);
  while (n > 0) {
    const ssize_t k = read(0, c, n);
    if (k <= 0) return false;
    c += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

std::uint32_t U32(const unsigned char* p) {
  return p[0] | p[1] << 8 | p[2] << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

void Say(const std::string& line) {
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t k = write(1, line.data() + done, line.size() - done);
    if (k <= 0) return;
    done += static_cast<std::size_t>(k);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "detections";
  for (char c = 0; c != '\n';) {  // the handshake line
    if (read(0, &c, 1) != 1) return 1;
  }
  Say("{\"protocol\":\"silbench-dut\",\"version\":1,\"mode\":\"" + mode +
      "\",\"name\":\"dut_echo_client\"}\n");
  std::vector<unsigned char> pixels;
  unsigned char h[64];
  while (ReadExactly(h, sizeof(h))) {
    std::int64_t index = 0;
    std::memcpy(&index, h + 8, sizeof(index));
    pixels.resize(static_cast<std::size_t>(U32(h + 32)) + U32(h + 36));
    if (!ReadExactly(pixels.data(), pixels.size())) return 1;
    Say("{\"frame\":" + std::to_string(index) +
        (mode == "events" ? ",\"signal\":false}\n" : ",\"detections\":[]}\n"));
  }
  return 0;
}
