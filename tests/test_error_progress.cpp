// SPDX-License-Identifier: GPL-3.0-or-later
#include <graft/core/error.h>
#include <graft/core/progress.h>

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace graft;

TEST(Error, CarriesCategoryProblemAndHint) {
  const Error e(ErrorCategory::io, "'x.off': no such file", "check the path");
  EXPECT_EQ(e.category(), ErrorCategory::io);
  EXPECT_EQ(std::string(e.what()), "'x.off': no such file; check the path");
  EXPECT_EQ(e.problem(), "'x.off': no such file");
  EXPECT_EQ(e.hint(), "check the path");
  const std::runtime_error& base = e;  // catchable as a standard exception
  EXPECT_EQ(std::string(base.what()), e.what());
  EXPECT_EQ(std::string(Error(ErrorCategory::internal, "p").what()), "p");
  EXPECT_STREQ(to_string(ErrorCategory::empty_selection), "empty_selection");
}

TEST(Progress, ThrottlesAndEndsEveryStageAtOne) {
  std::vector<std::pair<std::string, double>> calls;
  Progress p([&](std::string_view s, double f) {
    calls.emplace_back(std::string(s), f);
    return true;
  });
  for (int i = 0; i <= 10000; ++i) EXPECT_TRUE(p.report("a", i / 10000.0));
  for (int i = 0; i <= 10; ++i) EXPECT_TRUE(p.report("b", i / 10.0));
  std::size_t a = 0;
  for (const auto& c : calls) a += c.first == "a";
  EXPECT_LE(a, 102u);  // about a hundred calls per stage, not ten thousand
  EXPECT_GE(a, 50u);
  ASSERT_FALSE(calls.empty());
  EXPECT_EQ(calls.back(), std::make_pair(std::string("b"), 1.0));
  bool a_ended = false;
  for (const auto& c : calls) a_ended |= (c.first == "a" && c.second == 1.0);
  EXPECT_TRUE(a_ended);
  for (const auto& c : calls) {
    EXPECT_GE(c.second, 0.0);
    EXPECT_LE(c.second, 1.0);
  }
}

// A stage left below 1 (reported only at its start, or a loop that stopped early) is closed
// with 1 when the next begins and when the Progress goes out of scope; a cancel stops that.
TEST(Progress, ClosesStagesLeftBelowOne) {
  std::vector<std::pair<std::string, double>> calls;
  auto record = [&](std::string_view s, double f) {
    calls.emplace_back(std::string(s), f);
    return true;
  };
  {
    Progress p(record);
    EXPECT_TRUE(p.report("a", 0.0));
    EXPECT_TRUE(p.report("a", 0.4));
    EXPECT_TRUE(p.report("b", 0.0));
    EXPECT_TRUE(p.report("b", 1.0));
    EXPECT_TRUE(p.report("c", 0.3));
  }
  const std::vector<std::pair<std::string, double>> expected{{"a", 0.0}, {"a", 0.4}, {"a", 1.0}, {"b", 0.0},
                                                              {"b", 1.0}, {"c", 0.3}, {"c", 1.0}};
  EXPECT_EQ(calls, expected);
  calls.clear();
  {
    Progress p([&](std::string_view s, double f) {
      calls.emplace_back(std::string(s), f);
      return f < 1.0;  // cancels at the first end of a stage
    });
    EXPECT_TRUE(p.report("a", 0.2));
    EXPECT_FALSE(p.report("b", 0.0));  // closing "a" cancelled: "b" is not reported
    EXPECT_TRUE(p.cancelled());
  }
  const std::vector<std::pair<std::string, double>> cancelled{{"a", 0.2}, {"a", 1.0}};
  EXPECT_EQ(calls, cancelled);
}

TEST(Progress, CancelIsRememberedAndThrowsOnRequest) {
  int n = 0;
  Progress p([&](std::string_view, double f) {
    ++n;
    return f < 0.5;
  });
  EXPECT_TRUE(p.report("s", 0.1));
  EXPECT_FALSE(p.report("s", 0.6));
  EXPECT_TRUE(p.cancelled());
  EXPECT_FALSE(p.report("s", 0.9));
  EXPECT_EQ(n, 2);  // not called again after the cancel
  try {
    p.throw_if_cancelled("the test");
    ADD_FAILURE() << "no throw";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::cancelled);
  }
  Progress none;
  EXPECT_TRUE(none.report("x", 0.5));
  EXPECT_NO_THROW(none.throw_if_cancelled("x"));
}
