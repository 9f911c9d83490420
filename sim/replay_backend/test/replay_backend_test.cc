// The replay backend serves a recorded state stream one control period at a time, each step
// once (a lockstep gateway re-sends states while it waits), with its own step/stamp clock.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <pivot_idl/robot.h>
#include <pivot_idl/robotPubSubTypes.h>

#include <cmath>
#include <limits>

#include "pivot/mcap/writer.h"
#include "pivot/sim/replay_backend.h"

namespace pivot::sim {
namespace {

std::string WriteRecording(const std::vector<uint64_t>& steps) {
  const std::string path = ::testing::TempDir() + "/replay_backend_test.mcap";
  pivot::mcap::Writer writer(path);
  const uint16_t schema = writer.AddSchema("pivot::robot::RobotState", "omgidl", "module pivot { };");
  const uint16_t channel = writer.AddChannel(schema, "pivot/robot/state", "cdr");
  pivot::robot::RobotStatePubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  const auto half = HalfSittingPosture();
  uint64_t t = 1;
  for (uint64_t step : steps) {
    pivot::robot::RobotState s;
    s.step(step);
    s.stamp(0.005 * static_cast<double>(step));
    for (int i = 0; i < kNumJoints; ++i) s.q()[i] = half[i] + 1e-3 * static_cast<double>(step);
    s.ft()[kRightWrist].force().y(25.0 + static_cast<double>(step));
    EXPECT_TRUE(type.serialize(&s, &payload));
    writer.Write(channel, t, t, payload.data, payload.length);
    t += 5000000;
  }
  writer.Close();
  return path;
}

TEST(ReplayBackend, ServesEachRecordedStepOnceThenHoldsTheLast) {
  ReplayBackendOptions options;
  options.file = WriteRecording({0, 0, 1, 2, 2, 3});  // 0 and 2 re-sent
  ReplayBackend backend(options);
  std::string why;
  ASSERT_TRUE(backend.Configure(&why)) << why;
  ASSERT_TRUE(backend.Activate(&why)) << why;
  EXPECT_EQ(backend.size(), 4u);
  RobotSample s;
  for (uint64_t k = 0; k < 6; ++k) {
    ASSERT_TRUE(backend.Read(&s));
    const uint64_t recorded = std::min<uint64_t>(k, 3);
    EXPECT_EQ(s.step, k);
    EXPECT_DOUBLE_EQ(s.stamp, 0.005 * static_cast<double>(k));
    EXPECT_DOUBLE_EQ(s.ft[kRightWrist].force.y, 25.0 + static_cast<double>(recorded));
    EXPECT_DOUBLE_EQ(s.q[3], HalfSittingPosture()[3] + 1e-3 * static_cast<double>(recorded));
    ASSERT_TRUE(backend.Advance());
  }
  EXPECT_TRUE(backend.finished());
  // Commands still go through the guard: a NaN is refused and counted.
  JointTargets bad;
  bad.q = s.q;
  bad.q[5] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(backend.Write(bad));
  ASSERT_TRUE(backend.Read(&s));
  EXPECT_EQ(s.command_rejects, 1u);
}

TEST(ReplayBackend, BadRecordingsAreRefusedWithAReason) {
  ReplayBackendOptions options;
  std::string why;
  {
    ReplayBackend backend(options);
    EXPECT_FALSE(backend.Configure(&why));
    EXPECT_NE(why.find("no recording"), std::string::npos) << why;
  }
  options.file = "/nonexistent/run.mcap";
  {
    ReplayBackend backend(options);
    EXPECT_FALSE(backend.Configure(&why));
    EXPECT_NE(why.find("/nonexistent/run.mcap"), std::string::npos) << why;
  }
  options.file = WriteRecording({});
  {
    ReplayBackend backend(options);
    EXPECT_FALSE(backend.Configure(&why));
    EXPECT_NE(why.find("no pivot/robot/state messages"), std::string::npos) << why;
  }
}

}  // namespace
}  // namespace pivot::sim
