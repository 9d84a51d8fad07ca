#include "silbench/core/parse.h"

#include <stdexcept>

namespace silbench {

std::optional<double> ParseDouble(const std::string& text) {
  // std::stod reports bad text and overflow by throwing; this is the one place that turns them
  // into a value.
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size()) return std::nullopt;
    return v;
  } catch (const std::logic_error&) {  // invalid_argument, out_of_range
    return std::nullopt;
  }
}

}  // namespace silbench
