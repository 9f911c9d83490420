#include <gtest/gtest.h>

#include "pivot/operator_gateway/goal_tracker.h"

namespace og = pivot::operator_gateway;
using og::GoalStatus;

namespace {
std::vector<std::pair<std::string, GoalStatus>> Seq(const std::vector<og::GoalUpdate>& u) {
  std::vector<std::pair<std::string, GoalStatus>> s;
  for (const auto& x : u) s.emplace_back(x.goal_id, x.status);
  return s;
}
using P = std::pair<std::string, GoalStatus>;
}  // namespace

TEST(GoalTracker, AcceptExecuteSucceed) {
  og::GoalTracker t;
  std::vector<og::GoalUpdate> out;
  EXPECT_FALSE(t.Accept("a", {}, 7, &out));
  t.Executing(1, 7, {}, &out);
  t.Executing(2, 7, {}, &out);
  t.Finish(GoalStatus::kSucceeded, "ignored", {}, &out);
  EXPECT_EQ(Seq(out), (std::vector<P>{{"a", GoalStatus::kAccepted}, {"a", GoalStatus::kExecuting},
                                      {"a", GoalStatus::kExecuting}, {"a", GoalStatus::kSucceeded}}));
  EXPECT_EQ(out[0].steps_planned, 7u);
  EXPECT_EQ(out.back().steps_done, 2u);  // the terminal state keeps the progress
  EXPECT_TRUE(out.back().reason.empty());
  EXPECT_FALSE(t.active());
  // Nothing after the terminal state.
  out.clear();
  t.Executing(3, 7, {}, &out);
  t.Finish(GoalStatus::kAborted, "late", {}, &out);
  EXPECT_TRUE(out.empty());
}

TEST(GoalTracker, AbortKeepsTheReason) {
  og::GoalTracker t;
  std::vector<og::GoalUpdate> out;
  t.Accept("a", {}, 1, &out);
  t.Finish(GoalStatus::kAborted, "controller fault: balance", {}, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].status, GoalStatus::kAborted);
  EXPECT_EQ(out[1].reason, "controller fault: balance");
}

TEST(GoalTracker, RejectLeavesTheActiveGoalAlone) {
  og::GoalTracker t;
  std::vector<og::GoalUpdate> out;
  t.Accept("a", {}, 1, &out);
  t.Reject("b", "the goal id is empty", {}, &out);
  EXPECT_EQ(Seq(out), (std::vector<P>{{"a", GoalStatus::kAccepted}, {"b", GoalStatus::kRejected}}));
  ASSERT_TRUE(t.active());
  EXPECT_EQ(*t.active(), "a");
  EXPECT_TRUE(t.IsUsed("b"));  // a rejected id counts as used
}

TEST(GoalTracker, PreemptionCancelsTheOldGoalFirst) {
  og::GoalTracker t;
  std::vector<og::GoalUpdate> out;
  t.Accept("a", {}, 5, &out);
  t.Executing(2, 5, {}, &out);
  const auto pre = t.Accept("b", {}, 4, &out);
  ASSERT_TRUE(pre);
  EXPECT_EQ(*pre, "a");
  EXPECT_EQ(Seq(out), (std::vector<P>{{"a", GoalStatus::kAccepted}, {"a", GoalStatus::kExecuting},
                                      {"a", GoalStatus::kCanceled}, {"b", GoalStatus::kAccepted}}));
  EXPECT_EQ(out[2].steps_done, 2u);
  EXPECT_EQ(*t.active(), "b");
}

TEST(GoalTracker, CancelOnlyTheActiveGoal) {
  og::GoalTracker t;
  std::vector<og::GoalUpdate> out;
  EXPECT_FALSE(t.Cancel("nobody", "x", {}, &out));  // unknown: ignored
  t.Accept("a", {}, 1, &out);
  EXPECT_FALSE(t.Cancel("other", "x", {}, &out));
  EXPECT_TRUE(t.Cancel("a", "operator", {}, &out));
  EXPECT_FALSE(t.Cancel("a", "again", {}, &out));  // finished: ignored
  EXPECT_EQ(Seq(out), (std::vector<P>{{"a", GoalStatus::kAccepted}, {"a", GoalStatus::kCanceled}}));
  EXPECT_TRUE(out[1].reason.empty());  // the API's reason is for rejected/aborted goals
}

TEST(GoalTracker, DuplicateIdIsRejectedThenTheEarlierStateRestored) {
  og::GoalTracker t;
  std::vector<og::GoalUpdate> out;
  t.Accept("a", {}, 3, &out);
  t.Executing(1, 3, {}, &out);
  out.clear();
  t.Reject("a", "goal id 'a' was already used", {}, &out);
  EXPECT_EQ(Seq(out), (std::vector<P>{{"a", GoalStatus::kRejected}, {"a", GoalStatus::kExecuting}}));
  EXPECT_EQ(out[1].steps_done, 1u);
  ASSERT_TRUE(t.active());  // the earlier goal runs on
  EXPECT_EQ(t.Last("a")->status, GoalStatus::kExecuting);
}

TEST(GoalTracker, StatusNames) {
  EXPECT_STREQ(og::GoalStatusName(GoalStatus::kCanceled), "CANCELED");
  EXPECT_TRUE(og::IsTerminal(GoalStatus::kRejected));
  EXPECT_FALSE(og::IsTerminal(GoalStatus::kExecuting));
}
