#pragma once
// EXPECT_THROW_MATCHING(statement, Exception, regex): throws Exception whose what() matches regex
// (searched, not anchored), as Drake's DRAKE_EXPECT_THROWS_MESSAGE.

#include <gtest/gtest.h>

#include <regex>
#include <string>

#define EXPECT_THROW_MATCHING(statement, exception, pattern)                     \
  do {                                                                           \
    try {                                                                        \
      statement;                                                                 \
      ADD_FAILURE() << "expected " #exception " from " #statement;               \
    } catch (const exception& e) {                                               \
      EXPECT_TRUE(std::regex_search(std::string(e.what()), std::regex(pattern))) \
          << "message: " << e.what() << "\npattern: " << (pattern);              \
    }                                                                            \
  } while (false)
