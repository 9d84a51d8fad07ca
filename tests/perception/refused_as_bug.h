// For the tests that a stage refuses an invalid config as a bug of its caller (RequireValid,
// core/config_error.h: the scene loader validates first): a std::logic_error that is no
// ConfigError. ConfigError is a std::invalid_argument, itself a std::logic_error, so
// EXPECT_THROW(..., std::logic_error) alone would not tell them apart.
#pragma once

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace silbench::testing {

// What `construct` threw as a bug (RequireValid: "invalid <Config>: <key>: <why>"); a test
// failure and "" when it threw a std::invalid_argument (ConfigError) or nothing.
template <typename Construct>
std::string RefusedAsBug(Construct&& construct) {
  try {
    construct();
  } catch (const std::invalid_argument& e) {
    ADD_FAILURE() << "refused as bad input, not as a bug: " << e.what();
    return "";
  } catch (const std::logic_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "the invalid config was accepted";
  return "";
}

}  // namespace silbench::testing
