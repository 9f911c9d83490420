#pragma once
// Synthetic pivot data from rigid-body truth, for tests and the benchmark: a box follows a pivot
// sequence exactly (pivot_geometry), the hands hold it at known grasp offsets, and the hand
// forces satisfy the static equilibrium of the box (paper eqs. (3)-(4)) with the floor reaction
// at nu while pivoting, plus a squeeze; then Gaussian noise (seeded) on poses and wrenches.

#include <cstdint>
#include <vector>

#include "pivot/estimation/model.h"
#include "pivot/estimation/sample.h"
#include "pivot/pivot_geometry/pivot_motion.h"

namespace pivot::estimation::synthetic {

struct Config {
  EstimationModel model;        // geometry and nominal values the estimator will use
  ObjectParameters truth;       // set by PaperTruth() by default
  pivot_geometry::FloorPose initial{0.45, 0.0, 0.0};
  std::vector<pivot_geometry::PivotStep> steps = pivot_geometry::PaperTable2Sequence();
  double rest_before_s = 1.0;
  double rest_after_s = 1.0;
  double dt = 0.005;
  double squeeze_n = 25.0;     // along the line between the two contact points
  double rest_lift_n = 5.0;    // upward force each hand exerts while resting (floor takes the rest)
  bool lifted = false;         // true: the whole run is a free (lifted) box, no floor contact
  double force_std_n = 1.5;
  double torque_std_nm = 0.05;
  double position_std_m = 0.001;
  double rotation_std_rad = 0.001;
  bool give_vertex = true;     // label the pivot vertex (else leave it for the estimator)
  uint32_t seed = 1;
  // Fraction of samples that get a gross force outlier (added to the right hand), and its size.
  double outlier_fraction = 0.0;
  double outlier_n = 80.0;
  Config();
};

// The brief's truth: 3 kg, CoM (0.01, -0.02, 0.6) in the box frame, grasp offsets of a few mm
// and about a degree.
ObjectParameters PaperTruth(const EstimationModel& model);

// 5 ms samples over rest_before + sequence + rest_after. Throws std::runtime_error if the
// sequence is invalid.
std::vector<Sample> Generate(const Config& config);

}  // namespace pivot::estimation::synthetic
