#pragma once
// Shared assertion for the bad-input tests: the call throws InputError and its message names
// every given part (file, key, value).

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "nbv/core/error.hpp"

namespace nbv::test {

/// Expects an InputError whose message contains every string in `parts`.
template <typename F>
void expectInputError(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    for (const auto& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

}  // namespace nbv::test
