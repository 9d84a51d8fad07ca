// Strict text-to-number parsing that says when it fails instead of throwing: the whole text must
// be the number (std::stod's syntax: leading blanks, a sign, decimal or exponent form, inf, nan).
#pragma once

#include <optional>
#include <string>

namespace silbench {

// The number `text` spells, or nothing when it is not one whole number or is out of range.
std::optional<double> ParseDouble(const std::string& text);

}  // namespace silbench
