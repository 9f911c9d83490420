#include "pivot/robot_model/model.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

namespace pivot::robot_model {

const std::array<const char*, kNumJoints> kJointNames = {
    "rhy", "rhr", "rhp", "rk",  "rap", "rar",                // right leg
    "lhy", "lhr", "lhp", "lk",  "lap", "lar",                // left leg
    "ty",  "tp",  "hy",  "hp",                               // chest, neck
    "rsp", "rsr", "rsy", "re",  "rwy", "rwp", "rh",          // right arm
    "lsp", "lsr", "lsy", "le",  "lwy", "lwp", "lh"};         // left arm

namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::runtime_error("robot model " + path + ": " + what);
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y,
                                  pose.rotation.z).normalized().toRotationMatrix();
  x.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return x;
}

int JointNameIndex(const std::string& name) {
  for (int i = 0; i < kNumJoints; ++i) {
    if (name == kJointNames[i]) return i;
  }
  return -1;
}

// Order in which the file declares its non-fixed joints (urdfdom keeps joints in a map).
std::vector<std::string> DeclaredMovingJoints(const std::string& path) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    Fail(path, std::string("XML error: ") + doc.ErrorStr());
  }
  std::vector<std::string> names;
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) Fail(path, "no <robot> element");
  for (const tinyxml2::XMLElement* j = robot->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    const char* type = j->Attribute("type");
    const char* name = j->Attribute("name");
    if (type != nullptr && std::string(type) != "fixed" && name != nullptr) names.push_back(name);
  }
  return names;
}

}  // namespace

Model Model::FromUrdf(const std::string& urdf_path) {
  {
    std::ifstream f(urdf_path);
    if (!f.good()) Fail(urdf_path, "cannot open file");
  }
  const std::vector<std::string> declared = DeclaredMovingJoints(urdf_path);
  urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDFFile(urdf_path);
  if (!urdf) Fail(urdf_path, "urdfdom could not parse it (see the urdfdom message above)");
  if (!urdf->getRoot() || urdf->getRoot()->name != "waist") {
    Fail(urdf_path, "root link must be 'waist' (the floating base), found '" +
                        (urdf->getRoot() ? urdf->getRoot()->name : std::string()) + "'");
  }

  // Joint set and declaration order must match HRP-2 order exactly, so that the q layout and any
  // consumer iterating the file agree.
  for (size_t i = 0; i < declared.size(); ++i) {
    const int idx = JointNameIndex(declared[i]);
    if (idx < 0) {
      Fail(urdf_path, "moving joint '" + declared[i] + "' is not an HRP-2 joint name");
    }
    if (i >= static_cast<size_t>(kNumJoints) || declared[i] != kJointNames[i]) {
      Fail(urdf_path, "joint order mismatch: moving joint #" + std::to_string(i) + " is '" +
                          declared[i] + "', expected '" +
                          (i < static_cast<size_t>(kNumJoints) ? kJointNames[i] : "(none)") +
                          "' (HRP-2 order)");
    }
  }
  if (declared.size() != static_cast<size_t>(kNumJoints)) {
    Fail(urdf_path, "expected " + std::to_string(kNumJoints) + " moving joints, found " +
                        std::to_string(declared.size()) + " (first missing: '" +
                        kJointNames[declared.size()] + "')");
  }

  Model model;
  model.urdf_path_ = urdf_path;
  for (int i = 0; i < kNumJoints; ++i) model.joint_names_[i] = kJointNames[i];
  model.joint_body_.fill(-1);

  // Depth-first over links; fixed-joint children fold into the parent body.
  std::function<void(const urdf::LinkConstSharedPtr&, int, const Eigen::Isometry3d&)> visit =
      [&](const urdf::LinkConstSharedPtr& link, int body, const Eigen::Isometry3d& in_body) {
        Body& b = model.bodies_[body];
        if (link->inertial) {
          const urdf::Inertial& in = *link->inertial;
          if (!(in.mass >= 0.0) || !std::isfinite(in.mass)) {
            Fail(urdf_path, "link '" + link->name + "' has an invalid mass");
          }
          Eigen::Matrix3d I;
          I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
          const Eigen::Isometry3d x = in_body * ToIsometry(in.origin);
          const Eigen::Matrix3d Ib = x.linear() * I * x.linear().transpose();
          const Eigen::Vector3d c = x.translation();
          const double m_new = b.mass + in.mass;
          if (m_new > 0.0) {
            const Eigen::Vector3d com_new = (b.mass * b.com + in.mass * c) / m_new;
            auto shift = [](double m, const Eigen::Vector3d& d) {
              return (m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()))
                  .eval();
            };
            b.inertia = b.inertia + shift(b.mass, b.com - com_new) + Ib + shift(in.mass, c - com_new);
            b.com = com_new;
          }
          b.mass = m_new;
        }
        for (const urdf::CollisionSharedPtr& col : link->collision_array) {
          if (!col || !col->geometry) continue;
          CollisionShape s;
          s.link = link->name;
          s.name = col->name;
          s.body = body;
          s.placement = in_body * ToIsometry(col->origin);
          switch (col->geometry->type) {
            case urdf::Geometry::BOX: {
              const auto& g = static_cast<const urdf::Box&>(*col->geometry);
              s.type = CollisionShape::Type::kBox;
              s.size = Eigen::Vector3d(g.dim.x, g.dim.y, g.dim.z);
              break;
            }
            case urdf::Geometry::CYLINDER: {
              const auto& g = static_cast<const urdf::Cylinder&>(*col->geometry);
              s.type = CollisionShape::Type::kCylinder;
              s.size = Eigen::Vector3d(g.radius, g.length, 0.0);
              break;
            }
            case urdf::Geometry::SPHERE: {
              const auto& g = static_cast<const urdf::Sphere&>(*col->geometry);
              s.type = CollisionShape::Type::kSphere;
              s.size = Eigen::Vector3d(g.radius, 0.0, 0.0);
              break;
            }
            default:
              Fail(urdf_path, "link '" + link->name + "': only box, cylinder and sphere collision "
                              "shapes are supported");
          }
          model.shapes_.push_back(s);
        }
        model.frames_.push_back(Frame{link->name, body, in_body});

        for (const urdf::LinkSharedPtr& child : link->child_links) {
          const urdf::JointSharedPtr& j = child->parent_joint;
          const Eigen::Isometry3d placement = ToIsometry(j->parent_to_joint_origin_transform);
          if (j->type == urdf::Joint::FIXED) {
            visit(child, body, in_body * placement);
            continue;
          }
          if (j->type != urdf::Joint::REVOLUTE) {
            Fail(urdf_path, "joint '" + j->name + "' must be revolute or fixed");
          }
          const int ji = JointNameIndex(j->name);  // known valid: checked against `declared`
          if (!j->limits) Fail(urdf_path, "joint '" + j->name + "' has no <limit>");
          const urdf::JointLimits& l = *j->limits;
          if (!(l.lower < l.upper) || !(l.velocity > 0.0) || !(l.effort > 0.0)) {
            Fail(urdf_path, "joint '" + j->name +
                                "' needs lower < upper and positive velocity and effort limits");
          }
          Eigen::Vector3d axis(j->axis.x, j->axis.y, j->axis.z);
          if (!(axis.norm() > 1e-9)) Fail(urdf_path, "joint '" + j->name + "' has a zero axis");
          Body nb;
          nb.name = child->name;
          nb.parent = body;
          nb.joint = ji;
          nb.placement = in_body * placement;
          nb.axis = axis.normalized();
          nb.com.setZero();
          nb.inertia.setZero();
          model.bodies_.push_back(nb);
          const int child_body = static_cast<int>(model.bodies_.size()) - 1;
          model.joint_body_[ji] = child_body;
          model.limits_[ji] = JointLimits{l.lower, l.upper, l.velocity, l.effort};
          visit(child, child_body, Eigen::Isometry3d::Identity());
        }
      };

  Body root;
  root.name = urdf->getRoot()->name;
  root.placement.setIdentity();
  root.axis.setZero();
  root.com.setZero();
  root.inertia.setZero();
  model.bodies_.push_back(root);
  visit(urdf->getRoot(), 0, Eigen::Isometry3d::Identity());

  if (model.bodies_.size() > 64) Fail(urdf_path, "more than 64 bodies are not supported");
  for (int i = 0; i < kNumJoints; ++i) {
    if (model.joint_body_[i] < 0) Fail(urdf_path, std::string("joint '") + kJointNames[i] +
                                                      "' is not connected to the tree");
  }
  model.support_mask_.assign(model.bodies_.size(), 0ULL);
  model.total_mass_ = 0.0;
  for (size_t b = 0; b < model.bodies_.size(); ++b) {
    const int p = model.bodies_[b].parent;
    model.support_mask_[b] = (p >= 0 ? model.support_mask_[p] : 0ULL) | (1ULL << b);
    model.total_mass_ += model.bodies_[b].mass;
  }
  if (!(model.total_mass_ > 0.0)) Fail(urdf_path, "total mass is zero");
  for (int i = 0; i < kNumJoints; ++i) {
    model.lower_[i] = model.limits_[i].lower;
    model.upper_[i] = model.limits_[i].upper;
    model.velocity_[i] = model.limits_[i].velocity;
    model.effort_[i] = model.limits_[i].effort;
  }
  return model;
}

Model LoadModel(const std::string& urdf_path) { return Model::FromUrdf(urdf_path); }

int Model::FindFrame(const std::string& name) const {
  for (size_t i = 0; i < frames_.size(); ++i) {
    if (frames_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int Model::FrameIndex(const std::string& name) const {
  const int i = FindFrame(name);
  if (i < 0) throw std::out_of_range("robot model " + urdf_path_ + ": no frame '" + name + "'");
  return i;
}

int Model::JointIndex(const std::string& name) const {
  const int i = JointNameIndex(name);
  if (i < 0) throw std::out_of_range("robot model: no joint '" + name + "'");
  return i;
}

JointVector Model::HalfSitting() {
  JointVector q;
  q << 0, 0, -0.4538, 0.8727, -0.4189, 0,             // right leg
      0, 0, -0.4538, 0.8727, -0.4189, 0,              // left leg
      0, 0, 0, 0,                                     // chest, neck
      0.2618, -0.1745, 0, -0.5236, 0, 0, 0.1,         // right arm
      0.2618, 0.1745, 0, -0.5236, 0, 0, 0.1;          // left arm
  return q;
}

std::string DefaultUrdfPath() {
  const char* env = std::getenv("PIVOT_SOURCE_DIR");
  const std::string root = (env != nullptr && *env != '\0') ? env : PIVOT_ROBOT_MODEL_SOURCE_DIR;
  return root + "/sim/models/hrp2.urdf";
}

}  // namespace pivot::robot_model
