#pragma once
// The run summary (DESIGN §7 summary.json): figures of one recorded scene, computed from its
// MCAP recording, and the check of the scene's `expect:` bounds against them.
//
// Inputs read from the recording (messages are CDR with the 4-byte encapsulation header, decoded
// with the fastddsgen types; undecodable messages are counted in samples.decode_errors):
//   pivot/robot/state        RobotState       q, ankle F/T (support feet), stamps
//   pivot/sim/ground_truth   GroundTruth      waist + box pose, CoM, box mass/CoM, fell
//   pivot/control/status     ControlStatus    phase, forces, p_s, waist shift, steps, timing
//   pivot/control/plan_result PlanResult      accepted, reason, predicted_final
//   pivot/estimator/object   ObjectEstimate   (optional)
//   pivot/api/goal_state     GoalState        (optional; `goals:` scenarios)
//   pivot/api/goal           MoveBoxGoal      (optional; gives each goal id its target)
// State, truth and status are joined by their `step` field, never by arrival order (a lockstep
// gateway re-sends a state while it waits: the first copy of each step is kept). GoalState has no
// step, so a goal's terminal state is matched to the last truth sample the recorder logged before
// it (MCAP log_time, one recorder clock).
//
// Time: contact_force.*.first_contact_s is sim time from the first robot-state stamp (t0); the
// other *_s figures there are durations.
//
// Field list (null where not measurable):
//   scenario, ok, fell, sim_time_s (last state stamp - first), wall_time_s (RunInfo)
//   box.initial, box.final            truth [x, y, yaw] of the first / last truth sample; yaw of the
//                                     box x axis about world z, wrapped to (-pi, pi]
//   box.planned_final                 last accepted PlanResult.predicted_final, else the rigid-body
//                                     prediction (PredictSequence) of the spec's sequence from
//                                     box.pose, else null
//   box.displacement                  final - initial;  box.planned_displacement: planned - initial
//   box.error_vs_plan                 final - planned_final (yaw wrapped); box.error_vs_plan_xy_m its xy norm
//   box.final_tilt_rad                angle of the last truth box's z axis from the vertical (a
//                                     toppled box is ~pi/2 however close its floor pose is)
//   goals[]                           goal_id, status ("SUCCEEDED", ...), reason, target [x, y, yaw],
//                                     error_m (xy distance), error_yaw_rad (|wrapped yaw difference|),
//                                     both of the truth box at the goal's last state; steps_done
//   goals_total, goals_succeeded
//   contact_force.{right,left}        from ControlStatus.normal_force_* (20-sample mean squeeze):
//     first_contact_s                 first time > 2 N
//     settle_time_s                   from first contact until the force enters [f_d-3, f_d+3] N and
//                                     stays there >= 0.2 s (f_d = grasp.force)
//     mean_manip_n, min_manip_n, final_manip_n   over / at the end of PHASE_MANIPULATE
//     recover_time_s                  from the end of the last box motion (last MANIPULATE sample at
//                                     which box_planned_position/orientation still changed) until
//                                     the force is back in the band for 0.2 s
//   balance.max_ps_error_m, balance.mean_ps_error_m   |p_s - p_s_desired| over MANIPULATE
//   balance.waist_shift_x_m           waist_shift[0] of largest magnitude during MANIPULATE (signed)
//   hands.max_rotation_error_{right,left}_rad   ControlStatus.hand_rotation_error_* (measured pad
//                                     orientation vs the controller's target) over MANIPULATE: a pad
//                                     turned against its face tilts the box in the grasp
//   stepping.steps, stepping.steps_planned            ControlStatus steps_done / steps_planned at
//                                     each plan's last status, summed over the plans (a goal runs
//                                     one plan per pivot cycle, each counting from 0)
//   stepping.max_hand_error_m         per run of consecutive PHASE_STEP samples: hand pad positions
//                                     (FK r_hand_contact / l_hand_contact at truth base pose + state q)
//                                     in the TRUE box frame minus their value at the run's first
//                                     sample; max norm over both hands and all runs
//   stepping.min_com_margin_m         truth CoM xy vs the support polygon (SupportPolygon, soles
//                                     0.2172 x 0.138 m at FK r_sole / l_sole) over STEP samples; a
//                                     foot supports when the world-vertical component of its ankle
//                                     F/T force (sensor force rotated by FK r_ankle_ft / l_ankle_ft)
//                                     exceeds 30 N in magnitude. stepping.no_support_samples: STEP
//                                     samples with neither foot loaded (left out of the margin)
//   pivot_contact                     truth while the box rotates (MANIPULATE, contact_state 2):
//     rotating_samples                how many joined samples
//     floor_contact_fraction          share of them with any box-floor contact point
//     vertex_clearance_median_m, vertex_clearance_max_m   height of the lowest bottom vertex
//                                     above z = 0 (median, max): ~0 when the box stands on its
//                                     vertex, > 0 when the hands carry it clear of the floor
//   estimator.available               an ObjectEstimate was recorded
//   estimator.{mass, com, grasp_offset_left, grasp_offset_right} = {estimate, truth}
//                                     estimate: last ObjectEstimate, null unless valid and observable
//                                     truth: last truth box_mass / box_com (box frame: origin at the
//                                     bottom-face centre, so box_com = (0, 0, dz/2) + com_offset);
//                                     grasp offset truth: pad point (FK hand contact frame origin, the
//                                     undeformed outer pad surface) at the first MANIPULATE sample in
//                                     the truth box frame minus the nominal grasp point (mid-depth, on
//                                     the side face, at grasp.height; right hand on the -y face)
//   estimator.{mass_error_fraction, com_horizontal_error_m, grasp_offset_{left,right}_error_m}
//                                     estimate/truth - 1, |CoM xy error|, |grasp offset error| of
//                                     that estimate (null where it gives no number)
//   estimator.{t_s, residual_rms_sigma, message}   its stamp, whitened residual RMS (a model that
//                                     fits its data gives ~1) and the estimator's message
//   estimator.after_first_cycle       the same fields (and `available`) for the first estimate
//                                     whose newest sample is at or after the first PHASE_STEP
//                                     status: the estimate "after the first full pivot cycle",
//                                     before the step
//   timing.control_step_p99_us, timing.loop_period_p99_us   nearest-rank p99 of the status values > 0
//   timing.rtf                        sim_time_s / wall_time_s
//   plan.{received, accepted, reason, plan_id}   the last PlanResult (received = count)
//   control.{final_phase, final_message, fault, fault_message}   last status; any PHASE_FAULT and the
//                                     message of its first sample (phase names without "PHASE_")
//   samples.{state, truth, status, estimate, goal_state, plan_result, decode_errors}   counts
//   warnings[]                        what could not be computed and why (e.g. robot model missing)
// FinishSummary adds `ok` and `expectations[]`.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pivot/scenario/scenario.h"

namespace pivot::scenario {

/// What the caller (the `pivot scenario` command) knows about the run.
struct RunInfo {
  double wall_time_s = 0.0;  ///< wall-clock duration of the scene; <= 0: rtf is null
  std::string out_dir;       ///< written to the summary as `out_dir` (informational)
  /// Goal ids sent for spec.goals, in order (goal_ids[i] <-> spec.goals[i]). Used to give each
  /// goal its target when the recording has no pivot/api/goal messages; if empty, the goal ids
  /// seen on goal_state are matched to spec.goals in order of first appearance.
  std::vector<std::string> goal_ids;
  /// Robot model for forward kinematics; empty = pivot::robot_model::DefaultUrdfPath().
  std::string urdf_path;
};

/// Topic names read by ComputeSummary.
inline constexpr const char* kStateTopic = "pivot/robot/state";
inline constexpr const char* kTruthTopic = "pivot/sim/ground_truth";
inline constexpr const char* kStatusTopic = "pivot/control/status";
inline constexpr const char* kPlanResultTopic = "pivot/control/plan_result";
inline constexpr const char* kEstimateTopic = "pivot/estimator/object";
inline constexpr const char* kGoalStateTopic = "pivot/api/goal_state";
inline constexpr const char* kGoalTopic = "pivot/api/goal";

/// Computes the summary of a recorded run (see the field list above). `ok` is left false and
/// `expectations` empty: call CheckExpectations and FinishSummary. Throws std::runtime_error
/// (pivot::mcap::Error) naming the file when the recording cannot be opened or read; a recording
/// with missing topics gives nulls, never an exception. A truncated file (killed recorder) is read
/// up to its last complete chunk, with a warning.
nlohmann::json ComputeSummary(const ScenarioSpec& spec, const std::string& mcap_path,
                              const RunInfo& run);

/// Every summary path an `expect:` entry may name, one per leaf value, in the form
/// "box.final[3]" (a fixed-length array: index < 3) or "goals[].status" (any index). Kept beside
/// the summary writer; summary_test checks that a computed summary has exactly these leaves.
const std::vector<std::string>& SummaryPaths();

/// True when `elements` names a leaf of SummaryPaths() (indices within fixed lengths).
bool IsSummaryPath(const std::vector<PathElement>& elements);

/// Writes the summary as pretty JSON (2-space indent) with a final newline. Throws
/// std::runtime_error naming the path when it cannot be written.
void WriteSummary(const nlohmann::json& summary, const std::string& path);

/// A short human-readable report: box displacement vs plan, contact forces, p_s error, steps,
/// goals, and one PASS/FAIL line per expectation (when FinishSummary has run).
std::string SummaryReport(const nlohmann::json& summary);

}  // namespace pivot::scenario
