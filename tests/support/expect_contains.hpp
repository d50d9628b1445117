#pragma once
// EXPECT_CONTAINS(text, part): `text` contains `part` (plain GoogleTest: the test targets do not
// link gmock).
#include <gtest/gtest.h>

#include <string>

namespace skein::test {

inline ::testing::AssertionResult assertContains(const char* text_expr, const char* part_expr,
                                                 const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << text_expr << " does not contain " << part_expr
                                       << "\n  text: " << text << "\n  part: " << part;
}

}  // namespace skein::test

#define EXPECT_CONTAINS(text, part) EXPECT_PRED_FORMAT2(::skein::test::assertContains, text, part)
