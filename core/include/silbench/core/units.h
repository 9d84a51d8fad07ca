// Mathematical constants the whole tree shares (SI units everywhere; names say otherwise).
#pragma once

namespace silbench {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace silbench
