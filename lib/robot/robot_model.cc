#include "robot/robot_model.h"

#include <cmath>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include <urdf_parser/urdf_parser.h>

#include "common/error.h"
#include "robot/urdf_transmissions.h"

namespace kpam2 {
namespace {

Isometry3 ToIsometry(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  Isometry3 X = Isometry3::Identity();
  X.linear() = Quaternion(w, x, y, z).normalized().toRotationMatrix();
  X.translation() = Vector3(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

Geometry ToGeometry(const std::string& file, const std::string& where, const urdf::GeometrySharedPtr& g,
                    const urdf::Pose& origin) {
  Geometry out;
  out.X_LG = ToIsometry(origin);
  if (!g) throw InputError(file, where, "geometry element without a shape");
  switch (g->type) {
    case urdf::Geometry::BOX: {
      auto b = std::static_pointer_cast<urdf::Box>(g);
      out.shape = Geometry::Shape::kBox;
      out.size = Vector3(b->dim.x, b->dim.y, b->dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      auto c = std::static_pointer_cast<urdf::Cylinder>(g);
      out.shape = Geometry::Shape::kCylinder;
      out.radius = c->radius;
      out.length = c->length;
      break;
    }
    case urdf::Geometry::SPHERE: {
      auto s = std::static_pointer_cast<urdf::Sphere>(g);
      out.shape = Geometry::Shape::kSphere;
      out.radius = s->radius;
      break;
    }
    case urdf::Geometry::MESH: {
      auto m = std::static_pointer_cast<urdf::Mesh>(g);
      out.shape = Geometry::Shape::kMesh;
      std::string p = m->filename;
      const std::string prefix = "file://";
      if (p.rfind(prefix, 0) == 0) p = p.substr(prefix.size());
      if (!p.empty() && p[0] != '/') {
        const auto slash = file.find_last_of('/');
        p = (slash == std::string::npos ? std::string(".") : file.substr(0, slash)) + "/" + p;
      }
      out.mesh_path = p;
      out.mesh_scale = Vector3(m->scale.x, m->scale.y, m->scale.z);
      break;
    }
  }
  return out;
}

// urdfdom reports parse errors only on its console; find the common ones ourselves so that the
// message names the element.
[[noreturn]] void DiagnoseParseFailure(const std::string& path, const std::string& xml) {
  const auto first = xml.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || xml[first] != '<')
    throw InputError(path, "", "not an XML file (URDF expected)");
  if (xml.find("<robot") == std::string::npos)
    throw InputError(path, "", "no <robot> element: not a URDF");
  std::set<std::string> links;
  const std::regex link_re(R"(<link\s+name\s*=\s*\"([^\"]*)\")");
  for (std::sregex_iterator it(xml.begin(), xml.end(), link_re), end; it != end; ++it)
    links.insert((*it)[1]);
  const std::regex joint_re(R"(<joint\s+name\s*=\s*\"([^\"]*)\"[\s\S]*?</joint>)");
  const std::regex ref_re(R"(<(parent|child)\s+link\s*=\s*\"([^\"]*)\")");
  for (std::sregex_iterator it(xml.begin(), xml.end(), joint_re), end; it != end; ++it) {
    const std::string body = (*it)[0];
    for (std::sregex_iterator r(body.begin(), body.end(), ref_re); r != end; ++r) {
      if (!links.count((*r)[2]))
        throw InputError(path, "/robot/joint[@name='" + std::string((*it)[1]) + "']/" + std::string((*r)[1]),
                         "names unknown link '" + std::string((*r)[2]) + "'");
    }
  }
  throw InputError(path, "/robot", "urdfdom could not parse the URDF (malformed XML or element; see its message above)");
}

}  // namespace

RobotModel RobotModel::LoadUrdf(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open URDF file");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string xml = buf.str();
  if (xml.empty()) throw InputError(path, "", "URDF file is empty");
  urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDF(xml);
  if (!urdf_model) DiagnoseParseFailure(path, xml);

  RobotModel model;
  model.name_ = urdf_model->getName();
  model.source_ = path;
  urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (!root) throw InputError(path, "/robot", "no root link");

  // Breadth-first so that parents precede children.
  std::vector<urdf::LinkConstSharedPtr> queue{root};
  std::map<std::string, int> index;
  for (size_t qi = 0; qi < queue.size(); ++qi) {
    const urdf::LinkConstSharedPtr& ul = queue[qi];
    const std::string where = "/robot/link[@name='" + ul->name + "']";
    Link link;
    link.name = ul->name;
    if (auto pj = ul->parent_joint) {
      const std::string jwhere = "/robot/joint[@name='" + pj->name + "']";
      link.parent = index.at(pj->parent_link_name);
      link.joint_name = pj->name;
      link.X_PJ = ToIsometry(pj->parent_to_joint_origin_transform);
      switch (pj->type) {
        case urdf::Joint::FIXED: link.joint_type = JointType::kFixed; break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS: link.joint_type = JointType::kRevolute; break;
        case urdf::Joint::PRISMATIC: link.joint_type = JointType::kPrismatic; break;
        default: throw InputError(path, jwhere, "joint type not supported (fixed, revolute, continuous, prismatic)");
      }
      if (link.joint_type != JointType::kFixed) {
        const Vector3 axis(pj->axis.x, pj->axis.y, pj->axis.z);
        if (axis.norm() < 1e-9) throw InputError(path, jwhere + "/axis", "zero joint axis");
        link.axis_J = axis.normalized();
        if (pj->type == urdf::Joint::CONTINUOUS) {
          link.q_lower = -1e9;
          link.q_upper = 1e9;
        } else if (!pj->limits) {
          throw InputError(path, jwhere + "/limit", "moving joint without <limit>");
        } else {
          link.q_lower = pj->limits->lower;
          link.q_upper = pj->limits->upper;
        }
        if (pj->limits) {
          link.v_max = pj->limits->velocity;
          link.effort_max = pj->limits->effort;
        }
        if (link.v_max <= 0) throw InputError(path, jwhere + "/limit/@velocity", "velocity limit must be > 0");
        if (link.effort_max <= 0) throw InputError(path, jwhere + "/limit/@effort", "effort limit must be > 0");
        if (link.q_lower > link.q_upper) throw InputError(path, jwhere + "/limit", "lower > upper");
        if (pj->dynamics) {
          link.damping = pj->dynamics->damping;
          link.friction = pj->dynamics->friction;
          if (!std::isfinite(link.damping) || link.damping < 0)
            throw InputError(path, jwhere + "/dynamics/@damping", "damping must be a number >= 0");
          if (!std::isfinite(link.friction) || link.friction < 0)
            throw InputError(path, jwhere + "/dynamics/@friction", "friction must be a number >= 0");
        }
        link.q_index = model.num_positions_++;
      }
    }
    if (ul->inertial) {
      link.inertia.mass = ul->inertial->mass;
      const Isometry3 X_LI = ToIsometry(ul->inertial->origin);
      const auto& u = *ul->inertial;
      Matrix3 I_I;
      I_I << u.ixx, u.ixy, u.ixz, u.ixy, u.iyy, u.iyz, u.ixz, u.iyz, u.izz;
      link.inertia.p_LCm = X_LI.translation();
      link.inertia.I_Cm_L = X_LI.linear() * I_I * X_LI.linear().transpose();
    }
    const bool moving_or_below = link.parent >= 0;
    if (moving_or_below && link.joint_type != JointType::kFixed) {
      if (!ul->inertial) throw InputError(path, where + "/inertial", "moving link has no <inertial>");
      if (!(link.inertia.mass > 0)) throw InputError(path, where + "/inertial/mass", "moving link has zero or negative mass");
    }
    if (ul->inertial && link.inertia.mass < 0) throw InputError(path, where + "/inertial/mass", "negative mass");
    for (size_t i = 0; i < ul->collision_array.size(); ++i)
      link.collision.push_back(ToGeometry(path, where + "/collision[" + std::to_string(i) + "]",
                                          ul->collision_array[i]->geometry, ul->collision_array[i]->origin));
    for (size_t i = 0; i < ul->visual_array.size(); ++i) {
      Geometry g = ToGeometry(path, where + "/visual[" + std::to_string(i) + "]", ul->visual_array[i]->geometry,
                              ul->visual_array[i]->origin);
      if (auto mat = ul->visual_array[i]->material) g.rgba = Eigen::Vector4d(mat->color.r, mat->color.g, mat->color.b, mat->color.a);
      link.visual.push_back(g);
    }
    index[link.name] = static_cast<int>(model.links_.size());
    model.links_.push_back(std::move(link));
    for (const auto& child : ul->child_links) queue.push_back(child);
  }
  for (const auto& [joint, armature] : internal::ReadReflectedInertia(path, xml)) {
    bool found = false;
    for (Link& l : model.links_) {
      if (l.joint_name != joint) continue;
      if (l.joint_type == JointType::kFixed)
        throw InputError(path, "/robot/transmission", "a rotor inertia on the fixed joint '" + joint + "'");
      l.armature = armature;
      found = true;
    }
    if (!found) throw InputError(path, "/robot/transmission", "a rotor inertia on the unknown joint '" + joint + "'");
  }
  return model;
}

RobotModel RobotModel::WithAttachedBody(const std::string& parent_link, const std::string& name,
                                        const Isometry3& X_PO, const SpatialInertia& inertia,
                                        std::vector<Geometry> collision, std::vector<Geometry> visual) const {
  KPAM2_DEMAND(HasLink(parent_link), "unknown parent link " + parent_link);
  KPAM2_DEMAND(!HasLink(name), "link exists already: " + name);
  RobotModel out = *this;
  Link link;
  link.name = name;
  link.parent = LinkIndex(parent_link);
  link.joint_name = name + "_attachment";
  link.joint_type = JointType::kFixed;
  link.X_PJ = X_PO;
  link.inertia = inertia;
  link.collision = std::move(collision);
  link.visual = std::move(visual);
  out.links_.push_back(std::move(link));
  return out;
}

int RobotModel::LinkIndex(const std::string& name) const {
  for (size_t i = 0; i < links_.size(); ++i)
    if (links_[i].name == name) return static_cast<int>(i);
  throw std::out_of_range("robot model " + name_ + " has no link '" + name + "'");
}

bool RobotModel::HasLink(const std::string& name) const {
  for (const auto& l : links_)
    if (l.name == name) return true;
  return false;
}

int RobotModel::ChildLinkOfJoint(const std::string& joint_name) const {
  for (size_t i = 0; i < links_.size(); ++i)
    if (links_[i].parent >= 0 && links_[i].joint_name == joint_name) return static_cast<int>(i);
  throw std::out_of_range("robot model " + name_ + " has no joint '" + joint_name + "'");
}

std::vector<int> RobotModel::ChainPositions(int link) const {
  std::vector<int> out;
  for (int l = link; l > 0; l = links_[l].parent)
    if (links_[l].q_index >= 0) out.insert(out.begin(), links_[l].q_index);
  return out;
}

bool RobotModel::IsInSubtree(int link, int ancestor) const {
  for (int l = link; l >= 0; l = links_[l].parent)
    if (l == ancestor) return true;
  return false;
}

namespace {
template <typename F>
VectorX PerPosition(const std::vector<Link>& links, int n, F f) {
  VectorX out(n);
  for (const auto& l : links)
    if (l.q_index >= 0) out[l.q_index] = f(l);
  return out;
}
}  // namespace

VectorX RobotModel::PositionLower() const { return PerPosition(links_, num_positions_, [](const Link& l) { return l.q_lower; }); }
VectorX RobotModel::PositionUpper() const { return PerPosition(links_, num_positions_, [](const Link& l) { return l.q_upper; }); }
VectorX RobotModel::VelocityLimit() const { return PerPosition(links_, num_positions_, [](const Link& l) { return l.v_max; }); }
VectorX RobotModel::EffortLimit() const { return PerPosition(links_, num_positions_, [](const Link& l) { return l.effort_max; }); }

std::string DefaultRobotUrdfPath() { return std::string(KPAM2_SOURCE_DIR) + "/objects/robots/iiwa7.urdf"; }

}  // namespace kpam2
