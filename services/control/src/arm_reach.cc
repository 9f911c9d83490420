#include "pivot/control/arm_reach.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "pivot/control/pose_interpolation.h"
#include "pivot/robot_model/kinematics.h"

namespace pivot::control {

namespace pg = pivot::pivot_geometry;

bool ArmReachOptions::IsValid(std::string* why) const {
  std::ostringstream err;
  if (!(std::isfinite(grasp_height) && grasp_height > 0.0)) err << "ArmReachOptions.grasp_height must be > 0; ";
  if (!(std::isfinite(sample_dt) && sample_dt > 0.0 && sample_dt <= 0.1))
    err << "ArmReachOptions.sample_dt must be in (0, 0.1] s; ";
  if (iterations < 1 || iterations > 50) err << "ArmReachOptions.iterations must be in [1, 50]; ";
  if (!(std::isfinite(approach_s) && approach_s > 0.0)) err << "ArmReachOptions.approach_s must be > 0; ";
  if (why != nullptr) *why = err.str();
  return err.str().empty();
}

namespace {

WholeBodyIkOptions IkOptions(const ArmReachOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why);
  WholeBodyIkOptions ik = o.ik;
  ik.dt = o.sample_dt;
  ik.iterations = o.iterations;
  ik.momentum_gain = std::min(ik.momentum_gain, 0.5 / o.sample_dt);
  return ik;
}

void SetHands(const pg::BoxPose3& box, const Eigen::Vector3d grasp[2], const Eigen::Matrix3d pad[2],
              WholeBodyTargets* t) {
  t->right_hand.translation() = box * grasp[0];
  t->right_hand.linear() = box.rotation * pad[0];
  t->left_hand.translation() = box * grasp[1];
  t->left_hand.linear() = box.rotation * pad[1];
}

}  // namespace

ArmReachEvaluator::ArmReachEvaluator(const robot_model::Model& model, const ArmReachOptions& options)
    : options_(options),
      ik_(model, IkOptions(options)),
      standing_(robot_model::StandingConfiguration(model, robot_model::Model::HalfSitting())) {}

ArmReachResult ArmReachEvaluator::Evaluate(const pg::BoxGeometry& box, const pg::FloorPose& box_in_stance,
                                           const std::vector<pg::PivotStep>& items, double give_up_above) {
  ArmReachResult r;
  std::vector<pg::PivotStep> manipulation;
  for (const pg::PivotStep& s : items) {
    if (s.type == pg::StepType::kStep) break;
    manipulation.push_back(s);
  }
  const pg::SequencePrediction pred = pg::PredictSequence(box, box_in_stance, manipulation);
  if (!pred.ok) {
    r.error = "ArmReachEvaluator: " + pred.error;
    return r;
  }
  const Eigen::Vector3d grasp[2] = {box.GraspPoint(true, options_.grasp_height),
                                    box.GraspPoint(false, options_.grasp_height)};
  const Eigen::Matrix3d pad[2] = {pg::GraspPadRotation(true), pg::GraspPadRotation(false)};

  ik_.Reset(standing_);
  WholeBodyTargets t;
  t.right_foot = ik_.FramePose(ik_.right_foot_frame());
  t.left_foot = ik_.FramePose(ik_.left_foot_frame());
  t.com_reference = 0.5 * (t.right_foot.translation() + t.left_foot.translation()).head<2>();
  t.waist_height = ik_.FramePose(ik_.waist_frame()).translation().z();
  t.heading = 0.0;
  // Approach: the hanging hands to the first grasp along a min-jerk blend, as the controller's
  // approach does (a jump would leave the IK in another arm configuration).
  const Eigen::Isometry3d r0 = ik_.FramePose(ik_.right_hand_frame());
  const Eigen::Isometry3d l0 = ik_.FramePose(ik_.left_hand_frame());
  SetHands(pred.trajectory.PoseAt(0.0), grasp, pad, &t);
  const Eigen::Isometry3d r1 = t.right_hand, l1 = t.left_hand;
  const int approach = static_cast<int>(std::ceil(options_.approach_s / options_.sample_dt));
  for (int i = 1; i <= approach; ++i) {
    const double u = pg::MinJerk(static_cast<double>(i) / approach);
    t.right_hand = InterpolatePose(r0, r1, u);
    t.left_hand = InterpolatePose(l0, l1, u);
    if (!ik_.Step(t).ok) {
      r.error = "ArmReachEvaluator: the IK failed on the approach to the first grasp";
      return r;
    }
  }
  const double duration = pred.trajectory.duration();
  const int n = static_cast<int>(std::ceil(duration / options_.sample_dt));
  for (int i = 0; i <= n; ++i) {
    const double time = std::min(duration, i * options_.sample_dt);
    SetHands(pred.trajectory.PoseAt(time), grasp, pad, &t);
    const WholeBodyIkSummary s = ik_.Step(t);
    if (!s.ok) {
      r.error = "ArmReachEvaluator: the IK failed at t = " + std::to_string(time) + " s";
      return r;
    }
    const double worst_before = r.worst();
    r.max_normal_error[0] = std::max(r.max_normal_error[0], s.right_hand_normal_error);
    r.max_normal_error[1] = std::max(r.max_normal_error[1], s.left_hand_normal_error);
    r.max_position_error[0] = std::max(r.max_position_error[0], s.right_hand_position_error);
    r.max_position_error[1] = std::max(r.max_position_error[1], s.left_hand_position_error);
    if (r.worst() > worst_before) r.worst_time = time;
    if (r.worst() > give_up_above) {
      r.gave_up = true;
      break;
    }
  }
  r.ok = true;
  return r;
}

}  // namespace pivot::control
