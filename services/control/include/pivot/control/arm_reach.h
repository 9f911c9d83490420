// Kinematic arm reach of a pivot sequence from a robot stance.
//
// The hands hold the box between two flat pads, so a pad that cannot stay parallel to its face
// holds it on an edge: the box then turns or slides in the grasp where the hands cannot see it
// (goal-lateral, 25 Dec: in the failing last cycles of two noise seeds the right shoulder roll
// sat at its +10 deg adduction limit, the right pad turned 0.29 rad off its face and the box
// turned 0.1 rad or toppled in the grasp as it landed). The controller's reach check
// (ControllerOptions::reach_*) bounds only where the hand points go; this runs the whole-body
// IK itself (WholeBodyIk, the controller's tasks and weights, coarser steps) along the planned
// hand targets, so joint limits, the chest and the balance task all take their part, and
// reports how far each pad normal ends up off its face.
//
// Inputs: the box geometry, its resting pose in the robot's mid-feet frame (x forward, y left,
// the stance at the origin), the items (incline / rotate; step items end the evaluation, since
// the stance changes there) and ArmReachOptions. Outputs: ArmReachResult. The IK starts from the
// half-sitting posture and is led to the first grasp over ArmReachOptions::approach_s, as the
// controller's approach does. Deterministic; one evaluator is not thread-safe (it owns the IK
// workspace). Cost: ~20 ms for Table 2's 10 s cycle at the defaults (bench_control
// BM_ArmReachTable2, docs/PERFORMANCE.md).
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "pivot/control/whole_body_ik.h"
#include "pivot/pivot_geometry/box_geometry.h"
#include "pivot/pivot_geometry/pivot_motion.h"
#include "pivot/robot_model/model.h"

namespace pivot::control {

struct ArmReachOptions {
  // Task weights and limits of the controller's IK; dt, iterations and momentum_gain are
  // replaced by sample_dt, iterations and min(momentum_gain, 0.5 / sample_dt).
  WholeBodyIkOptions ik;
  double grasp_height = 0.62;  // pads' height above the bottom face [m], > 0
  // IK step along the plan [s], (0, 0.1]. 0.04 s with 3 iterations gives the pad-normal error
  // of the controller's 5 ms, 1-iteration IK within 0.02 rad on Table 2 and goal cycles.
  double sample_dt = 0.04;
  int iterations = 3;        // IK iterations per sample, [1, 50]
  double approach_s = 4.0;   // half-sitting to the first grasp [s], > 0
  bool IsValid(std::string* why) const;
};

struct ArmReachResult {
  bool ok = false;
  std::string error;  // why not ok (the items do not make a valid sequence)
  // Largest pad-normal error |z_target - z_pad| over the items, right and left [~rad].
  double max_normal_error[2] = {0.0, 0.0};
  double max_position_error[2] = {0.0, 0.0};  // [m]
  double worst_time = 0.0;  // when the larger normal error peaked [s from the first item]
  bool gave_up = false;     // stopped at Evaluate's give_up_above
  double worst() const { return std::max(max_normal_error[0], max_normal_error[1]); }
};

class ArmReachEvaluator {
 public:
  // Throws std::invalid_argument naming the bad option. The model must outlive this object.
  ArmReachEvaluator(const robot_model::Model& model, const ArmReachOptions& options);

  // `give_up_above`: stop as soon as a pad's normal error exceeds it (a stance search needs no
  // more of a candidate already worse than the best so far); the result then has
  // `gave_up` set and its maxima so far.
  ArmReachResult Evaluate(const pivot_geometry::BoxGeometry& box,
                          const pivot_geometry::FloorPose& box_in_stance,
                          const std::vector<pivot_geometry::PivotStep>& items,
                          double give_up_above = std::numeric_limits<double>::infinity());

  const ArmReachOptions& options() const { return options_; }

 private:
  ArmReachOptions options_;
  WholeBodyIk ik_;
  robot_model::ConfigVector standing_;
};

}  // namespace pivot::control
