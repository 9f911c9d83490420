// Fuzz-style robustness test of the goal path: 100k seeded random byte strings (pure noise and
// mutations of real encodings) decoded as MoveBoxGoal CDR and, when they decode, validated. It
// must never crash, and goals with non-finite or huge numbers must be rejected. Deterministic
// seed; the libFuzzer target (goal_fuzzer.cc, clang builds) explores the same path unseeded.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "pivot/operator_gateway/idl_adapters.h"

namespace og = pivot::operator_gateway;
namespace pg = pivot::pivot_geometry;

namespace {

og::ValidationContext Scene() {
  og::ValidationContext c;
  c.box_pose = pg::FloorPose{0.38, 0.0, 0.0};
  c.robot = pg::FloorPose{};
  c.id_used = [](const std::string& id) { return id == "used"; };
  return c;
}

double RandomDouble(std::mt19937_64& rng) {
  switch (rng() % 6) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return (rng() % 2 ? 1 : -1) * std::numeric_limits<double>::infinity();
    case 2: return std::uniform_real_distribution<double>(-1e300, 1e300)(rng);
    case 3: return std::uniform_real_distribution<double>(-1.0, 2.0)(rng);
    case 4: return 0.0;
    default: {
      double d;
      std::uint64_t bits = rng();
      std::memcpy(&d, &bits, sizeof d);
      return d;
    }
  }
}

}  // namespace

TEST(GoalFuzz, RandomCdrNeverCrashesAndBadNumbersAreRejected) {
  std::mt19937_64 rng(20261213);
  const og::GatewayModel model;
  const auto context = Scene();
  int decoded = 0, accepted = 0, bad_numbers = 0;
  for (int iter = 0; iter < 100000; ++iter) {
    std::vector<std::uint8_t> bytes;
    if (iter % 5 == 0) {
      // A real encoding with random fields, then a few flipped bytes.
      pivot::api::MoveBoxGoal g;
      std::string id(rng() % 70, 'x');
      for (char& ch : id) ch = static_cast<char>(rng() % 256);
      g.goal_id(id.substr(0, 64));
      g.target().x(RandomDouble(rng));
      g.target().y(RandomDouble(rng));
      g.target().yaw(RandomDouble(rng));
      g.position_tolerance(RandomDouble(rng));
      g.yaw_tolerance(RandomDouble(rng));
      bytes = og::EncodeMoveBoxGoal(g);
      const int flips = static_cast<int>(rng() % 4);
      for (int k = 0; k < flips && !bytes.empty(); ++k) bytes[rng() % bytes.size()] = static_cast<std::uint8_t>(rng());
    } else {
      bytes.resize(rng() % 160);
      for (auto& b : bytes) b = static_cast<std::uint8_t>(rng());
      if (bytes.size() >= 4 && rng() % 2) {  // a valid encapsulation header half of the time
        bytes[0] = 0;
        bytes[1] = 1;
        bytes[2] = bytes[3] = 0;
      }
    }
    const auto goal = og::DecodeMoveBoxGoal(bytes.data(), bytes.size());
    if (!goal) continue;
    ++decoded;
    const og::GoalRequest req = og::FromIdl(*goal);
    const og::ValidationResult r = og::ValidateGoal(req, model, context);
    const double nums[] = {req.target.x, req.target.y, req.target.yaw, req.position_tolerance, req.yaw_tolerance};
    bool finite = true, huge = false;
    for (double v : nums) {
      finite = finite && std::isfinite(v);
      huge = huge || std::abs(v) > 1e6;
    }
    if (!finite || huge) {
      ++bad_numbers;
      EXPECT_FALSE(r.ok) << "goal with non-finite/huge numbers accepted: " << req.target.x << " "
                         << req.target.y << " " << req.target.yaw;
    }
    if (!r.ok) {
      EXPECT_FALSE(r.reason.empty());
      EXPECT_LE(r.reason.size(), 400u);
    } else {
      ++accepted;
      EXPECT_FALSE(req.goal_id.empty());
      EXPECT_LE(std::hypot(req.target.x, req.target.y), 3.0 + 1e-9);
      EXPECT_TRUE(r.plan.ok);
    }
  }
  // The generator reaches every branch: many decodes, many bad numbers.
  EXPECT_GT(decoded, 10000);
  EXPECT_GT(bad_numbers, 5000);
  RecordProperty("decoded", decoded);
  RecordProperty("accepted", accepted);
}

TEST(GoalFuzz, EncodeDecodeRoundTrip) {
  pivot::api::MoveBoxGoal g;
  g.goal_id("round-trip");
  g.target().x(0.88);
  g.target().y(-0.1);
  g.target().yaw(0.3);
  g.position_tolerance(0.01);
  const auto bytes = og::EncodeMoveBoxGoal(g);
  const auto back = og::DecodeMoveBoxGoal(bytes.data(), bytes.size());
  ASSERT_TRUE(back);
  EXPECT_EQ(back->goal_id().to_string(), "round-trip");
  EXPECT_DOUBLE_EQ(back->target().y(), -0.1);
  EXPECT_DOUBLE_EQ(back->position_tolerance(), 0.01);
  EXPECT_FALSE(og::DecodeMoveBoxGoal(bytes.data(), 3));
  EXPECT_FALSE(og::DecodeMoveBoxGoal(nullptr, 0));
}
