// Serial arms from URDF (rtmanip/io/urdf.hpp), on urdfdom; TinyXML, urdfdom's own XML
// parser, gives the line of a syntax error and of every <link> and <joint>.
#include "rtmanip/io/urdf.hpp"
#include "rtmanip/io/format.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

namespace rtmanip::io {

namespace {

std::string located(const std::string& file, int line, const std::string& element,
                    const std::string& reason) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  for (const std::string* x : {&element, &reason}) {
    if (x->empty()) continue;
    if (!s.empty()) s += ": ";
    s += *x;
  }
  return s;
}

std::string quoted(const char* kind, const std::string& name) {
  return std::string(kind) + " '" + name + "'";
}

/// Collects console_bridge output (urdfdom's diagnostics) instead of printing it.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_WARN) return;
    if (!all_.empty()) all_ += "; ";
    all_ += text;
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (!errors_.empty()) errors_ += "; ";
      errors_ += text;
    }
  }
  [[nodiscard]] const std::string& all() const noexcept { return all_; }
  [[nodiscard]] const std::string& errors() const noexcept { return errors_; }

 private:
  std::string all_, errors_;
};

std::mutex g_console_mutex;  // console_bridge's output handler is process-global

/// urdfdom's model, or null; `messages` its warnings and errors, `errors` the errors alone
/// (urdfdom keeps a link whose <inertial> it could not read, and only says so).
urdf::ModelInterfaceSharedPtr parse_quietly(const std::string& xml, std::string& messages,
                                            std::string& errors) {
  const std::lock_guard<std::mutex> lock(g_console_mutex);
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (...) {
    console_bridge::restorePreviousOutputHandler();
    throw;
  }
  console_bridge::restorePreviousOutputHandler();
  messages = handler.all();
  errors = handler.errors();
  return model;
}

/// The <link> and <joint> elements of the file as TinyXML read them: names, lines and, for
/// joints, the parent and child link names; file order.
struct XmlJoint {
  std::string name, parent, child;
  int line = 0;
};
struct XmlIndex {
  std::vector<std::string> links;
  std::vector<XmlJoint> joints;
  std::map<std::string, int> link_line, joint_line;

  [[nodiscard]] int line_of_link(const std::string& name) const {
    const auto it = link_line.find(name);
    return it == link_line.end() ? 0 : it->second;
  }
  [[nodiscard]] int line_of_joint(const std::string& name) const {
    const auto it = joint_line.find(name);
    return it == joint_line.end() ? 0 : it->second;
  }
};

std::string attribute(const TiXmlElement* e, const char* name) {
  const char* v = e != nullptr ? e->Attribute(name) : nullptr;
  return v != nullptr ? v : "";
}

/// Reads the XML (a syntax error is refused at its line) and indexes the elements. A file
/// without <robot> gives an empty index (urdfdom then says what is wrong).
XmlIndex index_xml(const std::string& xml, const std::string& source) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error())
    throw UrdfError(source, doc.ErrorRow(), "",
                    std::string("not a valid URDF (") + doc.ErrorDesc() + ")");
  XmlIndex x;
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Value()) != "robot") return x;
  for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string kind = e->Value(), name = attribute(e, "name");
    if (name.empty()) continue;
    if (kind == "link") {
      x.links.push_back(name);
      x.link_line.emplace(name, e->Row());
    } else if (kind == "joint") {
      x.joints.push_back({name, attribute(e->FirstChildElement("parent"), "link"),
                          attribute(e->FirstChildElement("child"), "link"), e->Row()});
      x.joint_line.emplace(name, e->Row());
    }
  }
  return x;
}

/// One parent per link, no cycle, one root: what urdfdom checks only in part (it takes a
/// cycle beside a root, and names no line).
void check_tree(const XmlIndex& x, const std::string& source) {
  std::map<std::string, const XmlJoint*> parent_of;
  for (const XmlJoint& j : x.joints) {
    if (j.child.empty()) continue;
    const auto [it, fresh] = parent_of.emplace(j.child, &j);
    if (!fresh)
      throw UrdfError(source, j.line, quoted("joint", j.name),
                      "link '" + j.child + "' already has the parent joint '" + it->second->name +
                          "' (a URDF is a tree: one parent per link)");
  }
  for (const std::string& l : x.links) {
    std::set<std::string> seen{l};
    for (auto it = parent_of.find(l); it != parent_of.end();
         it = parent_of.find(it->second->parent)) {
      const XmlJoint& j = *it->second;
      if (!seen.insert(j.parent).second)
        throw UrdfError(source, j.line, quoted("joint", j.name),
                        "the joints form a cycle (link '" + j.parent + "' is its own ancestor)");
    }
  }
  std::vector<std::string> roots;
  for (const std::string& l : x.links)
    if (parent_of.count(l) == 0) roots.push_back(l);
  if (roots.size() > 1)
    throw UrdfError(source, x.line_of_link(roots[1]), quoted("link", roots[1]),
                    "a second root link (the first is '" + roots[0] +
                        "'): every link but the root needs a parent joint");
}

/// urdfdom's refusal, at the first joint or link its messages name ("joint [j]", "Link [a]")
/// that the file has.
[[noreturn]] void refuse_urdfdom(const XmlIndex& x, const std::string& source,
                                 const std::string& messages) {
  const std::regex named("([Jj]oint|[Ll]ink)\\s*\\[([^\\]]*)\\]");
  const std::string reason = "not a valid URDF (" + messages + ")";
  for (std::sregex_iterator it(messages.begin(), messages.end(), named), end; it != end; ++it) {
    const bool is_joint = (*it)[1].str()[0] == 'J' || (*it)[1].str()[0] == 'j';
    const std::string name = (*it)[2].str();
    const int line = is_joint ? x.line_of_joint(name) : x.line_of_link(name);
    if (line > 0) throw UrdfError(source, line, quoted(is_joint ? "joint" : "link", name), reason);
  }
  throw UrdfError(source, 0, "", reason);
}

Placement<double> to_placement(const urdf::Pose& pose) {
  double x, y, z, w;
  pose.rotation.getQuaternion(x, y, z, w);
  Eigen::Quaterniond qn(w, x, y, z);
  qn.normalize();
  Placement<double> p;
  p.R = qn.toRotationMatrix();
  p.p = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return p;
}

bool is_movable(const urdf::Joint& j) { return j.type != urdf::Joint::FIXED; }
bool one_dof(const urdf::Joint& j) {
  return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS ||
         j.type == urdf::Joint::PRISMATIC;
}

class ChainBuilder {
 public:
  ChainBuilder(const urdf::ModelInterface& model, const XmlIndex& xml, std::string source,
               const UrdfOptions& opt)
      : model_(model), xml_(xml), source_(std::move(source)), opt_(opt) {}

  SerialArmDescription build() {
    const urdf::LinkConstSharedPtr root = model_.getRoot();
    if (!root) fail(0, "", "the URDF has no root link");
    for (const std::string& name : xml_.links) {
      const urdf::LinkConstSharedPtr l = model_.getLink(name);
      if (l) inertia_.emplace(name, link_inertia(*l));
    }
    const std::vector<urdf::JointConstSharedPtr> path = chain_path(root);
    for (const auto& j : path)
      if (is_movable(*j)) chain_.insert(j->name);
    if (chain_.empty()) {
      if (opt_.tip_link.empty())
        fail(0, "", "the chain from link '" + root->name + "' has no movable joint");
      fail(xml_.line_of_link(opt_.tip_link), quoted("link", opt_.tip_link),
           "the chain from link '" + root->name + "' to the tip has no movable joint", "tip_link");
    }
    check_locked_options();
    if (!opt_.drop_beyond_tip) lock_off_chain_joints();

    SerialArmDescription d;
    d.name = model_.getName();
    d.base_link = root->name;
    d.gravity = opt_.gravity;
    // T: the current link frame in the current moving body's link frame (or the base).
    Placement<double> T = Placement<double>::identity();
    std::vector<LinkInertia<double>> body_inertia;
    std::string current_link = root->name;
    // Links before the first movable joint, and what hangs from them, belong to the base.
    for (std::size_t k = 0; k < path.size(); ++k) {
      const urdf::JointConstSharedPtr& j = path[k];
      const std::string next_on_path = k + 1 < path.size() ? path[k + 1]->name : std::string();
      const urdf::LinkConstSharedPtr child = model_.getLink(j->child_link_name);
      const Placement<double> origin = to_placement(j->parent_to_joint_origin_transform);
      if (j->type == urdf::Joint::FIXED) {
        T = T * origin;
        if (!body_inertia.empty())
          add_rigid(*child, T, next_on_path, body_inertia.back(), d.merged_links, false);
        current_link = child->name;
        continue;
      }
      SerialArmJointDescription jd;
      jd.name = j->name;
      jd.link = child->name;
      jd.joint = movable_joint(*j);
      jd.joint.placement = T * origin;
      d.joints.push_back(std::move(jd));
      body_inertia.emplace_back();
      T = Placement<double>::identity();
      add_rigid(*child, T, next_on_path, body_inertia.back(), d.merged_links, true);
      current_link = child->name;
    }
    for (std::size_t i = 0; i < d.joints.size(); ++i) d.joints[i].joint.link = body_inertia[i];
    d.tip = T;
    d.tip_link = current_link;
    for (const XmlJoint& xj : xml_.joints) {
      const auto it = lock_.find(xj.name);
      if (it == lock_.end()) continue;
      const urdf::JointConstSharedPtr j = model_.getJoint(xj.name);
      const std::string leader = j->mimic ? j->mimic->joint_name : std::string();
      d.locked_joints.push_back({xj.name, it->second, leader});
    }
    return d;
  }

 private:
  [[noreturn]] void fail(int line, const std::string& element, const std::string& reason,
                         const std::string& option = {}) const {
    throw UrdfError(source_, line, element, reason, option);
  }
  [[noreturn]] void fail_link(const std::string& name, const std::string& reason) const {
    fail(xml_.line_of_link(name), quoted("link", name), reason);
  }
  [[noreturn]] void fail_joint(const std::string& name, const std::string& reason,
                               const std::string& option = {}) const {
    fail(xml_.line_of_joint(name), quoted("joint", name), reason, option);
  }

  /// The child joints of `link` in file order (urdfdom keeps them in name order).
  std::vector<urdf::JointConstSharedPtr> children(const urdf::Link& link) const {
    std::vector<urdf::JointConstSharedPtr> c(link.child_joints.begin(), link.child_joints.end());
    std::stable_sort(c.begin(), c.end(), [this](const auto& a, const auto& b) {
      return xml_.line_of_joint(a->name) < xml_.line_of_joint(b->name);
    });
    return c;
  }

  /// True when the subtree below `link` (its child joints) has a movable joint.
  bool subtree_moves(const urdf::Link& link) const {
    for (const auto& j : link.child_joints) {
      if (is_movable(*j)) return true;
      const auto c = model_.getLink(j->child_link_name);
      if (c && subtree_moves(*c)) return true;
    }
    return false;
  }

  /// Up to `room` leaf links below `link`, depth first in file order.
  void leaves(const urdf::Link& link, std::vector<std::string>& out, std::size_t room) const {
    if (link.child_joints.empty()) {
      if (out.size() < room) out.push_back(link.name);
      return;
    }
    for (const auto& j : children(link))
      if (const auto c = model_.getLink(j->child_link_name)) leaves(*c, out, room);
  }

  std::vector<urdf::JointConstSharedPtr> chain_path(const urdf::LinkConstSharedPtr& root) const {
    std::vector<urdf::JointConstSharedPtr> path;
    if (!opt_.tip_link.empty()) {
      urdf::LinkConstSharedPtr link = model_.getLink(opt_.tip_link);
      if (!link) fail(0, quoted("link", opt_.tip_link), "the tip link does not exist", "tip_link");
      while (link->name != root->name) {
        const urdf::JointConstSharedPtr j = link->parent_joint;
        path.push_back(j);
        link = model_.getLink(j->parent_link_name);
      }
      return {path.rbegin(), path.rend()};
    }
    urdf::LinkConstSharedPtr link = root;
    for (;;) {
      std::vector<urdf::JointConstSharedPtr> moving;
      for (const auto& j : children(*link)) {
        const auto c = model_.getLink(j->child_link_name);
        if (is_movable(*j) || (c && subtree_moves(*c))) moving.push_back(j);
      }
      if (moving.empty()) return path;
      if (moving.size() > 1) {
        std::string names, tips;
        for (const auto& j : moving) names += (names.empty() ? "'" : ", '") + j->name + "'";
        constexpr std::size_t kShown = 6;
        std::vector<std::string> found;
        for (const auto& j : moving) leaves(*model_.getLink(j->child_link_name), found, kShown + 1);
        for (std::size_t i = 0; i < found.size() && i < kShown; ++i)
          tips += (tips.empty() ? "'" : ", '") + found[i] + "'";
        if (found.size() > kShown) tips += ", ...";
        fail_link(link->name, "the tree branches here (joints " + names +
                                  " lead to movable joints); name the tip link to choose the "
                                  "chain, e.g. '" +
                                  link->name +
                                  "' (where it branches: the "
                                  "branches are then locked) or a leaf: " +
                                  tips);
      }
      path.push_back(moving.front());
      link = model_.getLink(moving.front()->child_link_name);
    }
  }

  Eigen::Vector3d unit_axis(const urdf::Joint& j) const {
    Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (!axis.allFinite() || !(axis.norm() > 1e-9)) fail_joint(j.name, "the joint axis is zero");
    return axis.normalized();
  }

  SerialArmJoint<double> movable_joint(const urdf::Joint& j) const {
    SerialArmJoint<double> out;
    switch (j.type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS: out.type = JointType::revolute; break;
      case urdf::Joint::PRISMATIC: out.type = JointType::prismatic; break;
      case urdf::Joint::FLOATING:
        fail_joint(j.name,
                   "floating joints are not supported on the chain (serial arms on a "
                   "fixed base only)");
      case urdf::Joint::PLANAR:
        fail_joint(j.name,
                   "planar joints are not supported on the chain "
                   "(one-degree-of-freedom joints only)");
      default: fail_joint(j.name, "unknown joint type");
    }
    if (j.mimic)
      fail_joint(j.name, "mimic joints are not supported on the chain (joint '" +
                             j.mimic->joint_name +
                             "' drives it); off the chain they are locked with their leader");
    out.axis = unit_axis(j);
    if (j.dynamics) {
      out.friction.viscous = j.dynamics->damping;
      out.friction.coulomb = j.dynamics->friction;
    }
    out.friction.coulomb_width = opt_.coulomb_width;
    if (j.limits) {
      out.limits.effort = j.limits->effort;
      out.limits.velocity = j.limits->velocity;
      if (j.type != urdf::Joint::CONTINUOUS) {
        out.limits.lower = j.limits->lower;
        out.limits.upper = j.limits->upper;
      }
    }
    return out;
  }

  /// The inertia of one link in its own frame, checked as the model checks it; nothing for a
  /// massless frame (no <inertial>, or mass 0 with a zero tensor).
  std::optional<LinkInertia<double>> link_inertia(const urdf::Link& link) const {
    if (!link.inertial) return std::nullopt;
    const auto& in = *link.inertial;
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    if (in.mass == 0.0 && (I.array() == 0.0).all()) return std::nullopt;
    LinkInertia<double> li;
    li.mass = in.mass;
    const Placement<double> frame = to_placement(in.origin);
    li.com = frame.p;
    li.inertia = frame.R * I * frame.R.transpose();
    if (const char* e = detail::check_link(li)) fail_link(link.name, e);
    return li;
  }

  bool has_limits(const urdf::Joint& j) const {
    return j.limits && (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::PRISMATIC);
  }

  /// Every entry of UrdfOptions::locked_joints names a movable one-degree-of-freedom joint
  /// off the chain that is not a mimic joint, with a finite value within its limits.
  void check_locked_options() const {
    for (const auto& [name, value] : opt_.locked_joints) {
      const urdf::JointConstSharedPtr j = model_.getJoint(name);
      const char* option = "locked_joints";
      if (!j) fail(0, quoted("joint", name), "locked_joints names no joint of the URDF", option);
      const std::string takes = "; locked_joints takes the movable joints off the chain";
      if (opt_.drop_beyond_tip)
        fail_joint(name,
                   "nothing is locked with drop_beyond_tip (the subtrees off the chain are "
                   "left out)",
                   option);
      if (j->type == urdf::Joint::FIXED) fail_joint(name, "is a fixed joint" + takes, option);
      if (chain_.count(name) != 0) fail_joint(name, "is on the chain (it moves)" + takes, option);
      if (j->mimic)
        fail_joint(name,
                   "is a mimic joint (it follows joint '" + j->mimic->joint_name +
                       "'); name its leader in locked_joints",
                   option);
      if (!one_dof(*j))
        fail_joint(name,
                   "a floating or planar joint off the chain is locked at identity and "
                   "takes no value",
                   option);
      if (!std::isfinite(value)) fail_joint(name, "the locked value must be finite", option);
      if (has_limits(*j) && !(value >= j->limits->lower && value <= j->limits->upper))
        fail_joint(name,
                   "the locked value " + io::format_number(value, 6) +
                       " is outside the joint's limits [" + io::format_number(j->limits->lower, 6) +
                       ", " + io::format_number(j->limits->upper, 6) + "]",
                   option);
    }
  }

  /// The lock position of every movable joint off the chain, in file order.
  void lock_off_chain_joints() {
    for (const XmlJoint& xj : xml_.joints) {
      const urdf::JointConstSharedPtr j = model_.getJoint(xj.name);
      if (j && is_movable(*j) && chain_.count(xj.name) == 0) (void)lock_value(*j);
    }
  }

  double lock_value(const urdf::Joint& j) {
    if (const auto it = lock_.find(j.name); it != lock_.end()) return it->second;
    double v = 0.0;
    if (!one_dof(j)) {
      // floating, planar: identity, v = 0
    } else if (j.mimic) {
      const std::string& leader = j.mimic->joint_name;
      const urdf::JointConstSharedPtr lj = model_.getJoint(leader);
      if (!lj) fail_joint(j.name, "follows joint '" + leader + "' (mimic), which does not exist");
      if (chain_.count(leader) != 0)
        fail_joint(j.name, "follows joint '" + leader +
                               "' (mimic), which is on the chain: a "
                               "joint off the chain is locked and cannot follow a moving one");
      if (!one_dof(*lj))
        fail_joint(j.name, "follows joint '" + leader +
                               "' (mimic), which is not a revolute, "
                               "continuous or prismatic joint");
      if (!resolving_.insert(j.name).second)
        fail_joint(j.name, "follows joint '" + leader + "' (mimic) in a cycle of mimic joints");
      v = j.mimic->multiplier * lock_value(*lj) + j.mimic->offset;
      resolving_.erase(j.name);
    } else if (const auto it = opt_.locked_joints.find(j.name); it != opt_.locked_joints.end()) {
      v = it->second;
    } else if (has_limits(j) && !(j.limits->lower <= 0.0 && 0.0 <= j.limits->upper)) {
      v = j.limits->lower;
    }
    lock_.emplace(j.name, v);
    return v;
  }

  /// The child frame of a locked joint at its lock position, in the joint's frame.
  Placement<double> locked_motion(const urdf::Joint& j) const {
    Placement<double> m = Placement<double>::identity();
    if (!one_dof(j)) return m;
    const double v = lock_.at(j.name);
    const Eigen::Vector3d axis = unit_axis(j);
    if (j.type == urdf::Joint::PRISMATIC) {
      m.p = v * axis;
    } else {
      m.R = Eigen::AngleAxisd(v, axis).toRotationMatrix();
    }
    return m;
  }

  /// Adds `link` (at `T` in the body frame) and every subtree hanging from it, except the
  /// path continuation `skip_joint`, to the body's inertia: fixed joints as they are, locked
  /// joints at their lock position (with drop_beyond_tip, subtrees with a movable joint are
  /// left out). Counts the links merged besides the body's own.
  void add_rigid(const urdf::Link& link, const Placement<double>& T, const std::string& skip_joint,
                 LinkInertia<double>& acc, int& merged, bool own) const {
    if (!own) ++merged;
    if (const auto& li = inertia_.at(link.name)) acc = acc.merged(li->transformed(T));
    for (const auto& j : children(link)) {
      if (j->name == skip_joint) continue;
      const urdf::LinkConstSharedPtr c = model_.getLink(j->child_link_name);
      if (opt_.drop_beyond_tip && (is_movable(*j) || subtree_moves(*c))) continue;
      Placement<double> Tc = T * to_placement(j->parent_to_joint_origin_transform);
      if (is_movable(*j)) Tc = Tc * locked_motion(*j);
      add_rigid(*c, Tc, std::string(), acc, merged, false);
    }
  }

  const urdf::ModelInterface& model_;
  const XmlIndex& xml_;
  std::string source_;
  const UrdfOptions& opt_;
  std::map<std::string, std::optional<LinkInertia<double>>> inertia_;
  std::set<std::string> chain_;         // the movable joints of the chain
  std::map<std::string, double> lock_;  // joint -> lock position, off the chain
  std::set<std::string> resolving_;     // the mimic joints whose leader is being resolved
};

}  // namespace

UrdfError::UrdfError(std::string file, int line, std::string element, std::string reason,
                     std::string option)
    : std::runtime_error(located(file, line, element, reason)),
      file_(std::move(file)),
      line_(line),
      element_(std::move(element)),
      reason_(std::move(reason)),
      option_(std::move(option)) {}

SerialArmDescription parse_urdf(const std::string& xml, const std::string& source,
                                const UrdfOptions& options) {
  const XmlIndex index = index_xml(xml, source);
  check_tree(index, source);
  std::string messages, errors;
  const urdf::ModelInterfaceSharedPtr model = parse_quietly(xml, messages, errors);
  if (!model) refuse_urdfdom(index, source, messages);
  if (!errors.empty()) refuse_urdfdom(index, source, errors);
  if (!std::isfinite(options.coulomb_width) || !(options.coulomb_width > 0.0))
    throw UrdfError(source, 0, "", "the Coulomb smoothing width must be > 0", "coulomb_width");
  return ChainBuilder(*model, index, source, options).build();
}

SerialArmDescription load_urdf(const std::filesystem::path& file, const UrdfOptions& options) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw UrdfError(file.string(), 0, "", std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_urdf(ss.str(), file.string(), options);
}

namespace {

std::string xml_escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string exact(double v) { return format_number(v + 0.0, 17); }  // -0 written as 0

std::string triple(const Eigen::Vector3d& v) {
  return exact(v(0)) + " " + exact(v(1)) + " " + exact(v(2));
}

std::string origin(const Placement<double>& p) {
  return "<origin xyz=\"" + triple(p.p) + "\" rpy=\"" + triple(rpy_of(p.R)) + "\"/>";
}

bool is_identity(const Placement<double>& p) { return p.p.isZero(0.0) && p.R.isIdentity(0.0); }

}  // namespace

std::string to_urdf(const SerialArmDescription& d, const std::string& comment) {
  if (d.joints.empty()) throw std::invalid_argument("the arm has no joint");
  std::ostringstream out;
  out << "<?xml version=\"1.0\"?>\n";
  std::string note = comment;
  bool armature = false;
  for (const auto& j : d.joints) armature = armature || j.joint.armature != 0.0;
  if (armature) {
    if (!note.empty()) note += "\n";
    note +=
        "armature (reflected rotor inertia, kg m^2 or kg; no URDF element holds it),\n"
        "per joint, for a scenario's model.armature (or controller.model.armature): [";
    for (std::size_t i = 0; i < d.joints.size(); ++i)
      note += (i ? ", " : "") + exact(d.joints[i].joint.armature);
    note += "]";
  }
  if (note.find("--") != std::string::npos)
    throw std::invalid_argument("an XML comment cannot hold \"--\"");
  if (!note.empty()) out << "<!--\n" << note << "\n-->\n";
  const std::string base = d.base_link.empty() ? "base_link" : d.base_link;
  out << "<robot name=\"" << xml_escaped(d.name.empty() ? "arm" : d.name) << "\">\n";
  out << "  <link name=\"" << xml_escaped(base) << "\"/>\n";
  std::string parent = base;
  for (const auto& jd : d.joints) {
    const SerialArmJoint<double>& j = jd.joint;
    const JointLimits<double>& l = j.limits;
    const bool limited = std::isfinite(l.lower) && std::isfinite(l.upper);
    const bool prismatic = j.type == JointType::prismatic;
    if (prismatic && !limited)
      throw std::invalid_argument("joint '" + jd.name +
                                  "': a prismatic joint without position limits");
    const bool rated = std::isfinite(l.effort) && std::isfinite(l.velocity);
    if (limited && !rated)
      throw std::invalid_argument("joint '" + jd.name +
                                  "': position limits without an effort and a velocity limit");
    const char* type = prismatic ? "prismatic" : limited ? "revolute" : "continuous";
    out << "  <joint name=\"" << xml_escaped(jd.name) << "\" type=\"" << type << "\">\n"
        << "    <parent link=\"" << xml_escaped(parent) << "\"/>\n"
        << "    <child link=\"" << xml_escaped(jd.link) << "\"/>\n"
        << "    " << origin(j.placement) << "\n"
        << "    <axis xyz=\"" << triple(j.axis) << "\"/>\n";
    if (rated) {
      out << "    <limit effort=\"" << exact(l.effort) << "\" velocity=\"" << exact(l.velocity)
          << "\"";
      if (limited) out << " lower=\"" << exact(l.lower) << "\" upper=\"" << exact(l.upper) << "\"";
      out << "/>\n";
    }
    if (j.friction.viscous != 0.0 || j.friction.coulomb != 0.0)
      out << "    <dynamics damping=\"" << exact(j.friction.viscous) << "\" friction=\""
          << exact(j.friction.coulomb) << "\"/>\n";
    out << "  </joint>\n";
    const LinkInertia<double>& b = j.link;
    out << "  <link name=\"" << xml_escaped(jd.link) << "\">\n";
    if (b.mass != 0.0 || !b.inertia.isZero(0.0)) {
      const Eigen::Matrix3d& I = b.inertia;
      out << "    <inertial>\n"
          << "      <origin xyz=\"" << triple(b.com) << "\" rpy=\"0 0 0\"/>\n"
          << "      <mass value=\"" << exact(b.mass) << "\"/>\n"
          << "      <inertia ixx=\"" << exact(I(0, 0)) << "\" ixy=\"" << exact(I(0, 1))
          << "\" ixz=\"" << exact(I(0, 2)) << "\" iyy=\"" << exact(I(1, 1)) << "\" iyz=\""
          << exact(I(1, 2)) << "\" izz=\"" << exact(I(2, 2)) << "\"/>\n"
          << "    </inertial>\n";
    }
    out << "  </link>\n";
    parent = jd.link;
  }
  if (!is_identity(d.tip) || (!d.tip_link.empty() && d.tip_link != parent)) {
    const std::string tip =
        d.tip_link.empty() || d.tip_link == parent ? parent + "_tip" : d.tip_link;
    out << "  <joint name=\"" << xml_escaped(tip) << "_joint\" type=\"fixed\">\n"
        << "    <parent link=\"" << xml_escaped(parent) << "\"/>\n"
        << "    <child link=\"" << xml_escaped(tip) << "\"/>\n"
        << "    " << origin(d.tip) << "\n"
        << "  </joint>\n"
        << "  <link name=\"" << xml_escaped(tip) << "\"/>\n";
  }
  out << "</robot>\n";
  return out.str();
}

SerialArmDescription load_urdf(const std::filesystem::path& directory,
                               const std::filesystem::path& file, const UrdfOptions& options) {
  return load_urdf(file.is_absolute() ? file : directory / file, options);
}

}  // namespace rtmanip::io
