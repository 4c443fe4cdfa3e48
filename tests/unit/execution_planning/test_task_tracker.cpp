// The task tracker without DDS or a clock: tasks walked through selection, answers, resends,
// retries and timeouts by handing each step its time.
#include <gtest/gtest.h>

#include "afford/common/error.hpp"
#include "afford/execution_planning/task_tracker.hpp"

namespace ep = afford::execution_planning;
using afford::geometry::Pose3;
using Eigen::Vector3d;
using std::chrono::seconds;
using Time = ep::TaskTracker::Clock::time_point;

namespace {

ep::ReachableHypothesis hypothesis(std::uint64_t id, const Vector3d& p, double certainty) {
  ep::ReachableHypothesis h;
  h.id = id;
  h.end_effector_poses = {Pose3(Eigen::Quaterniond::Identity(), p)};
  h.primitive_ids = {static_cast<std::uint32_t>(100 + id)};
  h.beliefs = {{"G-Pr", certainty, 1.0}};
  h.stability = {{"left_hand", 0.8, true}, {"right_hand", 0.8, true}};
  return h;
}

ep::IncomingTask task(const std::string& id, const std::string& label = "G-Pr",
                      const std::string& frame = "") {
  ep::IncomingTask t;
  t.task.request_id = id;
  t.task.label = label;
  t.region_frame = frame;
  return t;
}

ep::TaskTrackerParams params() {
  ep::TaskTrackerParams p;
  p.task_timeout = 10.0;
  p.max_attempts = 2;
  p.planning_time = 1.0;  // answers awaited 11 s
  return p;
}

// Two graspable hypotheses 0.5 m apart (beyond the 0.1 m exclusion radius), the first better.
const std::vector<ep::ReachableHypothesis> kTwo{hypothesis(1, {0.5, 0.2, 1.0}, 0.9),
                                                hypothesis(2, {0.5, -0.3, 1.0}, 0.6)};

const std::chrono::system_clock::time_point kStamp{std::chrono::nanoseconds(1234567890123456789)};

ep::HypothesesView view(const std::vector<ep::ReachableHypothesis>& hs) {
  return {&hs, kStamp, true, Pose3()};
}

}  // namespace

TEST(TaskTracker, ASelectedHypothesisIsRequestedAndItsPlanAnswersTheTask) {
  ep::TaskTracker tracker(params());
  const Time t0;
  auto out = tracker.step(t0, {task("t")}, {}, view(kTwo));
  EXPECT_EQ(out.tasks, 1u);
  ASSERT_EQ(out.requests.size(), 1u);
  EXPECT_EQ(out.requests[0].request_id, "t#1");
  EXPECT_EQ(out.requests[0].selection.hypothesis_id, 1u);
  EXPECT_EQ(out.requests[0].sends, 1);
  EXPECT_EQ(out.requests[0].data_stamp, kStamp) << "the hypotheses' stamp goes with the request";
  EXPECT_TRUE(out.settled.empty());
  EXPECT_EQ(tracker.pending(), 1u);

  // An answer to another request changes nothing; the attempt's answer settles the task.
  out = tracker.step(t0 + seconds(1), {}, {{"u#1", ep::plan_status::kSuccess, ""}}, view(kTwo));
  EXPECT_TRUE(out.settled.empty());
  EXPECT_TRUE(out.requests.empty()) << "one attempt in flight at a time";
  out = tracker.step(t0 + seconds(2), {}, {{"t#1", ep::plan_status::kSuccess, ""}}, view(kTwo));
  ASSERT_EQ(out.settled.size(), 1u);
  const ep::TaskOutcome& o = out.settled[0];
  EXPECT_TRUE(o.success);
  EXPECT_EQ(o.request_id, "t");
  EXPECT_EQ(o.label, "G-Pr");
  EXPECT_EQ(o.plan_id, "t#1");
  EXPECT_EQ(o.attempts, 1);
  EXPECT_EQ(o.selection.hypothesis_id, 1u);
  EXPECT_EQ(tracker.pending(), 0u);
}

TEST(TaskTracker, AFailedPlanTriesTheNextHypothesisAndMaxAttemptsEndsIt) {
  ep::TaskTracker tracker(params());
  const Time t0;
  tracker.step(t0, {task("t")}, {}, view(kTwo));
  auto out = tracker.step(t0 + seconds(1), {}, {{"t#1", 3, "IK failed"}}, view(kTwo));
  ASSERT_EQ(out.requests.size(), 1u);
  EXPECT_EQ(out.requests[0].request_id, "t#2");
  EXPECT_EQ(out.requests[0].selection.hypothesis_id, 2u) << "the place tried is left out";
  ASSERT_EQ(out.notes.size(), 1u);
  EXPECT_EQ(out.notes[0], "task 't': attempt 1 on hypothesis 1: IK failed");
  out = tracker.step(t0 + seconds(2), {}, {{"t#2", 4, "no path"}}, view(kTwo));
  ASSERT_EQ(out.settled.size(), 1u);
  EXPECT_FALSE(out.settled[0].success);
  EXPECT_EQ(out.settled[0].status, 4) << "the last attempt's status";
  EXPECT_EQ(out.settled[0].reason, "every attempt failed; last attempt 2 on hypothesis 2: no path");
  EXPECT_EQ(out.settled[0].attempts, 2);
}

TEST(TaskTracker, AnUnansweredRequestIsSentAgainThreeTimesThenTheTaskFails) {
  ep::TaskTracker tracker(params());
  EXPECT_EQ(tracker.answer_time(), std::chrono::duration_cast<ep::TaskTracker::Clock::duration>(seconds(11)));
  Time now;
  tracker.step(now, {task("t")}, {}, view(kTwo));
  for (int resend = 1; resend <= ep::TaskTracker::kMaxResends; ++resend) {
    EXPECT_TRUE(tracker.step(now + seconds(11), {}, {}, view(kTwo)).requests.empty())
        << "not before the answer time has passed";
    now += seconds(12);
    const auto out = tracker.step(now, {}, {}, view(kTwo));
    ASSERT_EQ(out.requests.size(), 1u) << "resend " << resend;
    EXPECT_EQ(out.requests[0].request_id, "t#1") << "the same request";
    EXPECT_EQ(out.requests[0].sends, 1 + resend);
  }
  now += seconds(12);
  const auto out = tracker.step(now, {}, {}, view(kTwo));
  ASSERT_EQ(out.settled.size(), 1u);
  EXPECT_EQ(out.settled[0].status, ep::plan_status::kPlanningFailed);
  EXPECT_EQ(out.settled[0].reason, "no answer from the reach planner to 't#1' (sent 4 times)");
  // A late answer to a settled task is nobody's.
  EXPECT_TRUE(tracker.step(now, {}, {{"t#1", 0, ""}}, view(kTwo)).settled.empty());
}

TEST(TaskTracker, ATaskWaitsForAHypothesisUntilItsTimeout) {
  ep::TaskTracker tracker(params());
  const std::vector<ep::ReachableHypothesis> none;
  const ep::HypothesesView nothing{&none, {}, false, Pose3()};
  const Time t0;
  EXPECT_TRUE(tracker.step(t0, {task("t")}, {}, nothing).settled.empty());
  EXPECT_TRUE(tracker.step(t0 + seconds(9), {}, {}, nothing).settled.empty());
  const auto out = tracker.step(t0 + seconds(10), {}, {}, nothing);
  ASSERT_EQ(out.settled.size(), 1u);
  EXPECT_EQ(out.settled[0].status, ep::plan_status::kNoHypothesis);
  EXPECT_NE(out.settled[0].reason.find("(nothing arrived on /afford/reachable)"), std::string::npos)
      << out.settled[0].reason;
  // Hypotheses arriving before the timeout serve a waiting task.
  tracker.step(t0, {task("u")}, {}, nothing);
  EXPECT_EQ(tracker.step(t0 + seconds(5), {}, {}, view(kTwo)).requests.size(), 1u);
}

TEST(TaskTracker, WhatCanNeverBeServedIsRefusedAtOnceAndRepeatsAreOneTask) {
  auto p = params();
  p.labels = {"G-Pr", "Sp"};
  ep::TaskTracker tracker(p);
  const Time t0;
  auto out = tracker.step(t0,
                          {task("frame", "G-Pr", "camera"), task("label", "Fly"), task("name", "G Pr"),
                           task(std::string(300, 'x')), task("ok"), task("ok")},
                          {}, view(kTwo));
  EXPECT_EQ(out.tasks, 6u);
  EXPECT_EQ(out.bad_inputs, 4u);
  EXPECT_EQ(out.repeated, 1u);
  ASSERT_EQ(out.errors.size(), 1u);
  EXPECT_NE(out.errors[0].find("300 bytes; at most 256"), std::string::npos) << out.errors[0];
  ASSERT_EQ(out.settled.size(), 3u);
  for (const auto& o : out.settled) EXPECT_EQ(o.status, ep::plan_status::kInvalidRequest) << o.request_id;
  EXPECT_EQ(out.settled[0].reason, "region frame_id 'camera' is not the world frame 'world'");
  EXPECT_EQ(out.settled[1].reason, "affordance_label 'Fly' is not a label of the hierarchy; known: G-Pr, Sp");
  EXPECT_NE(out.settled[2].reason.find("is not an affordance label"), std::string::npos);
  EXPECT_EQ(out.requests.size(), 1u);
  EXPECT_EQ(tracker.pending(), 1u);
  EXPECT_EQ(tracker.step(t0, {task("ok")}, {}, view(kTwo)).repeated, 1u) << "pending: still a repeat";

  p.max_attempts = 0;
  EXPECT_THROW(ep::TaskTracker{p}, afford::InvalidInput);
  p.max_attempts = 1;
  p.task_timeout = -1;
  EXPECT_THROW(ep::TaskTracker{p}, afford::InvalidInput);
}
