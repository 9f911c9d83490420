#include "pivot/operator_gateway/idl_adapters.h"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace pivot::operator_gateway {

namespace ctl = pivot::control;
namespace api = pivot::api;

GoalRequest FromIdl(const api::MoveBoxGoal& g) {
  GoalRequest r;
  r.goal_id = g.goal_id().to_string();
  r.target = pg::FloorPose{g.target().x(), g.target().y(), g.target().yaw()};
  r.position_tolerance = g.position_tolerance();
  r.yaw_tolerance = g.yaw_tolerance();
  return r;
}

pg::FloorPose FloorOf(const std::array<double, 3>& p, const std::array<double, 4>& q) {
  Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  if (!(quat.norm() > 1e-9) || !std::isfinite(quat.norm())) quat = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d x_axis = quat.normalized() * Eigen::Vector3d::UnitX();
  return pg::FloorPose{p[0], p[1], std::atan2(x_axis.y(), x_axis.x())};
}

ControlSnapshot FromIdl(const ctl::ControlStatus& s) {
  ControlSnapshot c;
  c.stamp = s.stamp();
  c.step = s.step();
  const int phase = static_cast<int>(s.phase());
  c.phase = phase >= 0 && phase <= static_cast<int>(Phase::kFault) ? static_cast<Phase>(phase) : Phase::kFault;
  c.plan_id = s.plan_id().to_string();
  c.message = s.message().to_string();
  c.segment_index = s.segment_index();
  c.box_estimate_valid = s.box_estimate_valid();
  c.box_estimate = FloorOf(s.box_position(), s.box_orientation());
  c.box_planned = FloorOf(s.box_planned_position(), s.box_planned_orientation());
  c.base_x = s.base_position()[0];
  c.base_y = s.base_position()[1];
  c.base_z = s.base_position()[2];
  const auto& q = s.base_orientation();
  Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
  if (!(quat.norm() > 1e-9) || !std::isfinite(quat.norm())) quat = Eigen::Quaterniond::Identity();
  quat.normalize();
  const Eigen::Vector3d x_axis = quat * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d z_axis = quat * Eigen::Vector3d::UnitZ();
  c.base_yaw = std::atan2(x_axis.y(), x_axis.x());
  c.base_tilt_rad = std::acos(std::max(-1.0, std::min(1.0, z_axis.z())));
  return c;
}

PlanAnswer FromIdl(const ctl::PlanResult& r) {
  PlanAnswer a;
  a.plan_id = r.plan_id().to_string();
  a.accepted = r.accepted();
  a.reason = r.reason().to_string();
  a.predicted_final = pg::FloorPose{r.predicted_final()[0], r.predicted_final()[1], r.predicted_final()[2]};
  return a;
}

api::GoalStatus ToIdl(GoalStatus s) {
  switch (s) {
    case GoalStatus::kAccepted: return api::GOAL_ACCEPTED;
    case GoalStatus::kRejected: return api::GOAL_REJECTED;
    case GoalStatus::kExecuting: return api::GOAL_EXECUTING;
    case GoalStatus::kSucceeded: return api::GOAL_SUCCEEDED;
    case GoalStatus::kAborted: return api::GOAL_ABORTED;
    case GoalStatus::kCanceled: return api::GOAL_CANCELED;
  }
  return api::GOAL_ABORTED;
}

GoalStatus FromIdl(api::GoalStatus s) {
  switch (s) {
    case api::GOAL_ACCEPTED: return GoalStatus::kAccepted;
    case api::GOAL_REJECTED: return GoalStatus::kRejected;
    case api::GOAL_EXECUTING: return GoalStatus::kExecuting;
    case api::GOAL_SUCCEEDED: return GoalStatus::kSucceeded;
    case api::GOAL_ABORTED: return GoalStatus::kAborted;
    case api::GOAL_CANCELED: return GoalStatus::kCanceled;
  }
  return GoalStatus::kAborted;
}

api::GoalState ToIdl(const GoalUpdate& u) {
  api::GoalState g;
  g.goal_id(u.goal_id.substr(0, 64));
  g.status(ToIdl(u.status));
  g.reason(u.reason.substr(0, 255));
  g.box().x(u.box.x);
  g.box().y(u.box.y);
  g.box().yaw(u.box.yaw);
  g.steps_done(u.steps_done);
  g.steps_planned(u.steps_planned);
  return g;
}

ctl::PivotPlan ToIdl(const PlanRequest& r, const GatewayModel& model) {
  if (r.items.size() > 64)
    throw std::length_error("a pivot plan message holds at most 64 items, the cycle has " +
                            std::to_string(r.items.size()));
  ctl::PivotPlan p;
  p.plan_id(r.plan_id.substr(0, 64));
  p.box_size({model.box.dx(), model.box.dy(), model.box.dz()});
  p.box_mass(model.box_mass);
  p.box_pose({r.box_pose.x, r.box_pose.y, r.box_pose.yaw});
  p.grasp_height(model.grasp_height);
  p.grasp_force(model.grasp_force);
  p.start_time(r.start_time);
  for (const pg::PivotStep& s : r.items) {
    ctl::PlanItem it;
    it.duration_s(s.duration_s);
    switch (s.type) {
      case pg::StepType::kIncline: it.type(ctl::ITEM_INCLINE); break;
      case pg::StepType::kRotate: it.type(ctl::ITEM_ROTATE); break;
      case pg::StepType::kStep: it.type(ctl::ITEM_STEP); break;
    }
    if (s.type == pg::StepType::kStep) {
      it.distance_m(s.distance_m);
      it.lateral_m(s.lateral_m);
      it.turn_rad(s.turn_rad);
    } else {
      it.vertex(pg::VertexName(s.vertex));
      it.axis({s.axis.x(), s.axis.y(), s.axis.z()});
      it.angle_rad(s.angle_rad);
    }
    p.items().push_back(it);
  }
  return p;
}

ctl::ControlCommand ToIdl(const CommandRequest& c, std::uint64_t seq) {
  ctl::ControlCommand m;
  m.seq(seq);
  m.kind(c.kind == CommandKind::kHold ? ctl::COMMAND_HOLD : ctl::COMMAND_RESET);
  m.reason(c.reason.substr(0, 64));
  return m;
}

std::optional<api::MoveBoxGoal> DecodeMoveBoxGoal(const std::uint8_t* data, std::size_t size) {
  if (data == nullptr || size < 4) return std::nullopt;
  try {
    // fastcdr reads in place; the buffer is not written.
    eprosima::fastcdr::FastBuffer buffer(const_cast<char*>(reinterpret_cast<const char*>(data)), size);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.read_encapsulation();
    api::MoveBoxGoal g;
    g.deserialize(cdr);
    return g;
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return std::nullopt;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::vector<std::uint8_t> EncodeMoveBoxGoal(const api::MoveBoxGoal& g) {
  std::vector<std::uint8_t> bytes(api::MoveBoxGoal::getCdrSerializedSize(g) + 8);
  eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(bytes.data()), bytes.size());
  eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  g.serialize(cdr);
  bytes.resize(cdr.getSerializedDataLength());
  return bytes;
}

}  // namespace pivot::operator_gateway
