#include "urdf_tree.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include <urdf_parser/urdf_parser.h>

namespace pivot {
namespace sim {
namespace internal {
namespace {

Eigen::Isometry3d ToIso(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() =
      Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized()
          .toRotationMatrix();
  return t;
}

}  // namespace

int UrdfTree::FindLink(const std::string& name) const {
  for (size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

bool UrdfTree::LinkBelow(int l, int ancestor) const {
  for (int k = l; k >= 0; k = links[k].parent_link) {
    if (k == ancestor) return true;
  }
  return false;
}

void UrdfTree::BodyPoses(const Eigen::Isometry3d& base, const std::array<double, kNumJoints>& q,
                         std::vector<Eigen::Isometry3d>* poses) const {
  poses->resize(bodies.size());
  (*poses)[0] = base;
  for (size_t b = 1; b < bodies.size(); ++b) {
    const TreeBody& tb = bodies[b];
    (*poses)[b] = (*poses)[tb.parent] * tb.placement *
                  Eigen::AngleAxisd(q[tb.joint], tb.axis);
  }
}

bool LoadUrdfTree(const std::string& path, UrdfTree* tree, std::string* error) {
  auto fail = [&](const std::string& msg) {
    if (error) *error = "URDF " + path + ": " + msg;
    return false;
  };
  {
    std::ifstream f(path);
    if (!f.good()) return fail("cannot open file");
  }
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDFFile(path);
  } catch (const std::exception& e) {
    return fail(std::string("parse error: ") + e.what());
  }
  if (!model) return fail("urdfdom could not parse the file");
  urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) return fail("no root link");

  *tree = UrdfTree();
  tree->joint_body.fill(-1);
  std::string err;

  // Adds a link's inertial and collisions to `body`, the link sitting at `body_T_link`.
  auto add_link = [&](const urdf::Link& link, int body, const Eigen::Isometry3d& body_T_link,
                      int link_index) {
    TreeBody& tb = tree->bodies[body];
    if (link.inertial && link.inertial->mass > 0.0) {
      const urdf::Inertial& in = *link.inertial;
      const Eigen::Isometry3d body_T_in = body_T_link * ToIso(in.origin);
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Eigen::Matrix3d R = body_T_in.linear();
      const Eigen::Matrix3d I_body = R * I * R.transpose();
      const Eigen::Vector3d c = body_T_in.translation();
      // Combine with what the body already has, both about the new common CoM.
      const double m0 = tb.mass, m1 = in.mass, m = m0 + m1;
      const Eigen::Vector3d com = (m0 * tb.com + m1 * c) / m;
      auto shift = [](double mass, const Eigen::Vector3d& d) {
        return (mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()))
            .eval();
      };
      tb.inertia = tb.inertia + shift(m0, tb.com - com) + I_body + shift(m1, c - com);
      tb.com = com;
      tb.mass = m;
    }
    for (const auto& col : link.collision_array) {
      if (!col || !col->geometry) continue;
      Shape s;
      s.placement = body_T_link * ToIso(col->origin);
      s.link = link_index;
      s.name = col->name;
      switch (col->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto* g = static_cast<const urdf::Box*>(col->geometry.get());
          s.type = Shape::Type::kBox;
          s.size = Eigen::Vector3d(g->dim.x, g->dim.y, g->dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto* g = static_cast<const urdf::Cylinder*>(col->geometry.get());
          s.type = Shape::Type::kCylinder;
          s.size = Eigen::Vector3d(g->radius, g->length, 0.0);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto* g = static_cast<const urdf::Sphere*>(col->geometry.get());
          s.type = Shape::Type::kSphere;
          s.size = Eigen::Vector3d(g->radius, 0.0, 0.0);
          break;
        }
        default:
          err = "link " + link.name + ": only box, cylinder and sphere collisions are supported";
          return;
      }
      if (!(s.size.array() >= 0.0).all() || s.size[0] <= 0.0) {
        err = "link " + link.name + ": collision geometry with non-positive size";
        return;
      }
      tb.shapes.push_back(s);
    }
  };

  std::function<void(const urdf::Link&, int, const Eigen::Isometry3d&, int)> fold =
      [&](const urdf::Link& link, int body, const Eigen::Isometry3d& body_T_link, int parent_link) {
        if (!err.empty()) return;
        const int li = static_cast<int>(tree->links.size());
        tree->links.push_back({link.name, parent_link, body, body_T_link});
        add_link(link, body, body_T_link, li);
        for (const auto& child : link.child_links) {
          if (!err.empty()) return;
          const urdf::Joint& j = *child->parent_joint;
          const Eigen::Isometry3d body_T_joint =
              body_T_link * ToIso(j.parent_to_joint_origin_transform);
          if (j.type == urdf::Joint::FIXED) {
            fold(*child, body, body_T_joint, li);
          } else if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) {
            const int ji = JointIndex(j.name);
            if (ji < 0) {
              err = "joint " + j.name + " is not one of the 30 HRP-2 joint names";
              return;
            }
            if (tree->joint_body[ji] >= 0) {
              err = "joint " + j.name + " appears twice";
              return;
            }
            TreeBody nb;
            nb.link_name = child->name;
            nb.parent = body;
            nb.joint = ji;
            nb.placement = body_T_joint;
            nb.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z);
            if (nb.axis.norm() < 1e-9) {
              err = "joint " + j.name + " has a zero axis";
              return;
            }
            nb.axis.normalize();
            if (!j.limits) {
              err = "joint " + j.name + " has no <limit>";
              return;
            }
            nb.lower = j.limits->lower;
            nb.upper = j.limits->upper;
            nb.velocity = j.limits->velocity;
            nb.effort = j.limits->effort;
            if (j.type == urdf::Joint::CONTINUOUS) {
              nb.lower = -1e3;
              nb.upper = 1e3;
            }
            if (!(nb.effort > 0.0) || !(nb.velocity > 0.0)) {
              err = "joint " + j.name + " needs positive effort and velocity limits";
              return;
            }
            const int bi = static_cast<int>(tree->bodies.size());
            tree->joint_body[ji] = bi;
            tree->bodies.push_back(nb);
            fold(*child, bi, Eigen::Isometry3d::Identity(), li);
          } else {
            err = "joint " + j.name + ": only revolute, continuous and fixed joints are supported";
            return;
          }
        }
      };

  TreeBody base;
  base.link_name = root->name;
  tree->bodies.push_back(base);
  fold(*root, 0, Eigen::Isometry3d::Identity(), -1);
  if (!err.empty()) return fail(err);
  for (int j = 0; j < kNumJoints; ++j) {
    if (tree->joint_body[j] < 0) return fail(std::string("missing joint ") + kJointNames[j]);
  }
  for (const TreeBody& b : tree->bodies) {
    if (!(b.mass > 0.0)) return fail("body " + b.link_name + " has no mass");
    tree->total_mass += b.mass;
  }
  return true;
}

}  // namespace internal
}  // namespace sim
}  // namespace pivot
