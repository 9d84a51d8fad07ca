// Seed derivation for independent random streams. There is no global RNG: every consumer builds
// its own std::mt19937_64 (or counter-based stream) from the run seed and a stream label.
#pragma once

#include <cstdint>

namespace silbench {

// SplitMix64 finaliser: a bijective 64-bit mix.
constexpr std::uint64_t Mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// Seed of stream `stream` (a fixed label per consumer) and sub-index `index` (e.g. frame number).
constexpr std::uint64_t StreamSeed(std::uint64_t run_seed, std::uint64_t stream,
                                   std::uint64_t index = 0) {
  return Mix64(Mix64(Mix64(run_seed) ^ stream) ^ index);
}

// Stream labels, fixed forever so that outputs stay reproducible across versions.
enum class RandomStream : std::uint64_t {
  kBeamJitter = 0x6265616d,       // "beam"
  kDepthNoise = 0x64657074,       // "dept"
  kRgbNoise = 0x72676220,         // "rgb "
  kBeltRipple = 0x72697070,       // "ripp"
  kTargetPlacement = 0x706c6163,  // "plac"
  kNoiseBank = 0x62616e6b,        // "bank"
};

}  // namespace silbench
