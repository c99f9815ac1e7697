#pragma once
// Shared by the task-space controller entries (cartesian_impedance, operational_space,
// force): the task frame a scenario names (reference.frame), the Cartesian target the law
// tracks, the gain keys they share, and the report every task-space run adds (the frame's
// pose and its target per sample; the pose-error metrics).
//
// The target at sample time t:
//   - a Cartesian reference (reference.type cartesian_path or cartesian_hold): the path of
//     via-poses from the frame's pose at the initial q (minimum jerk, slerp), or the pose
//     held (the initial one where no pose is given);
//   - a joint reference: its image through the forward kinematics, the pose x(q_r), the
//     twist J(q_r) q_r' and the acceleration J q_r'' + J' q_r'. So every joint reference shape, a table included, drives a
//     task-space law, and with the initial q held the arm is held where it starts.
// Stepped from outside without a time (ExternalController::step, t = NaN), the joint
// reference the caller gives is the target.
#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "entries/controllers/common.hpp"
#include "rtmanip/core/cartesian_reference.hpp"
#include "rtmanip/core/pose.hpp"
#include "rtmanip/control/cartesian_impedance.hpp"
#include "rtmanip/control/task_space.hpp"

namespace rtmanip::cli {

/// The plant whose task frame is the one reference.frame names: the tip where it names
/// none (or the tip's link), else the origin of the named moving link. Fails at
/// reference.frame for a name that is no link of the arm.
template <class P>
P with_named_task_frame(const RunSpec& spec, const P& plant) {
  const std::string& name = spec.reference.cartesian.frame;
  const int link = task_frame_link(spec.model(), name);
  if (link == -2)
    spec.scenario.root.child("reference")
        .fail("frame", "no link '" + name + "' of the arm carries a task frame (links: " +
                           task_frame_names(spec.model()) + ")");
  return link < 0 ? plant : plant.with_task_frame(link);
}

/// The Cartesian target of a task-space law at t (the header's comment): a CartesianPath
/// built once, or the joint reference through the forward kinematics.
template <class P>
class TaskTarget {
 public:
  static constexpr int NJ = P::kInputs;
  using Joints = Vector<double, NJ>;

  /// `plant` carries the task frame (with_named_task_frame); q0 the initial joints.
  TaskTarget(const RunSpec& spec, const P& plant, const Joints& q0)
      : plant_(plant), cartesian_(spec.reference.cartesian.given) {
    if (!cartesian_) return;
    const ReferenceBlock::Cartesian& c = spec.reference.cartesian;
    const Placement<double> start = plant_.task_frame(q0).pose;
    const io::Params r = spec.scenario.root.child("reference");
    if (!c.path) {
      Placement<double> hold = start;
      if (!c.poses.empty()) {
        hold.p = c.poses.front().position;
        if (c.poses.front().rotation) hold.R = *c.poses.front().rotation;
      }
      path_.reset(hold, 0.0);
      return;
    }
    path_.reset(start, c.at);
    Placement<double> pose = start;
    for (const ReferenceBlock::CartesianPose& w : c.poses) {
      pose.p = w.position;
      if (w.rotation) pose.R = *w.rotation;
      if (!path_.append(pose, w.duration)) r.fail("waypoints", "a via-pose is not finite");
    }
  }

  /// The target pose, twist and acceleration at t from the joint reference r.
  [[nodiscard]] CartesianSample<double> at(double t,
                                           const ReferenceValue<double, NJ>& r) const noexcept {
    if (cartesian_ && std::isfinite(t)) return path_.at(t);
    const TaskFrame<double, NJ> f = plant_.task_frame(r.value);
    CartesianSample<double> s;
    s.pose = f.pose;
    s.velocity = f.jacobian * r.rate;
    s.acceleration = f.jacobian * r.acceleration;
    if constexpr (TaskAccelerationPlant<P>)
      s.acceleration += plant_.task_bias_acceleration(r.value, r.rate);
    return s;
  }
  [[nodiscard]] const P& plant() const noexcept { return plant_; }

 private:
  P plant_;
  CartesianPath<double, 16> path_;
  bool cartesian_;
};

/// The joint positions the model starts at (the default posture and the path's start).
template <class P>
Vector<double, P::kInputs> initial_joints(const RunSpec& spec, const P& plant) {
  return plant.joint_state(typename P::State(spec.model().x0)).template head<P::kInputs>();
}

/// The null-space keys of a task-space law's gains (NullSpacePostureGains,
/// control/task_space.hpp): nullspace_stiffness, nullspace_damping (per joint, 0) and
/// posture (per joint, default q0).
template <int NJ>
void read_posture(const io::Params& c, const Vector<double, NJ>& q0,
                  NullSpacePostureGains<double, NJ>& g) {
  g.nullspace_stiffness = per_joint<NJ>(c, "nullspace_stiffness", 0.0);
  g.nullspace_damping = per_joint<NJ>(c, "nullspace_damping", 0.0);
  g.posture = c.has("posture") ? per_joint<NJ>(c, "posture", 0.0) : q0;
}

/// Six task-axis values [x y z; rx ry rz] (a number broadcasts; absent: 0).
inline Vector<double, 6> per_task_axis(const io::Params& c, std::string_view key) {
  const std::vector<double> v = read_per_joint(c, key, 6, 0.0);
  return Eigen::Map<const Vector<double, 6>>(v.data());
}

/// The keys of Cartesian impedance's gains (CartesianImpedanceGains): stiffness, damping
/// (6 each; damping all 0: from damping_ratio), damping_ratio, the null-space posture
/// (read_posture), coriolis and u_max (per joint). Not validated here.
template <int NJ>
void read_impedance_gains(const io::Params& c, const Vector<double, NJ>& q0,
                          CartesianImpedanceGains<double, NJ>& g) {
  g.stiffness = per_task_axis(c, "stiffness");
  g.damping = per_task_axis(c, "damping");
  g.damping_ratio = c.non_negative("damping_ratio", 1.0);
  read_posture<NJ>(c, q0, g);
  g.coriolis = c.boolean("coriolis", false);
  g.u_max = per_joint<NJ>(c, "u_max", 0.0);
}

/// The reference map of a task-space law: the target at t, packed by `Pack` into the
/// law's reference vector (cartesian_impedance_reference, operational_space_reference).
template <class P, class Pack>
struct PackedTarget {
  TaskTarget<P> target;
  Pack pack;
  auto operator()(double t, const ReferenceValue<double, P::kInputs>& r) const noexcept {
    return pack(target.at(t, r));
  }
};

template <class P>
class TaskReport;

/// The job of a task-space law `ctl` (built on `plant`, the model's plant with the named
/// task frame) over the model's plant: its target from the reference, packed by `pack`,
/// the measurement `measure` (the joint state by default) and the report Report<P>,
/// constructed from (spec, target) (the task report by default).
template <template <class> class Report = TaskReport, class P, class C, class Pack,
          class Measure = JointState>
std::unique_ptr<Job> task_space_job(const RunSpec& spec, const P& model_plant, const P& plant,
                                    C ctl, Pack pack, Measure measure = {}) {
  const TaskTarget<P> target(spec, plant, initial_joints(spec, plant));
  PackedTarget<P, Pack> to_reference{target, pack};
  Report<P> report(spec, target);
  return make_job(
      [spec, model_plant, ctl, to_reference, report, measure](io::OutputSet& out) mutable {
        return run_closed_loop(spec, model_plant, ctl, measure, to_reference, out, report);
      });
}

/// The columns and metrics of a task-space run: the frame's position and its target's
/// (m), the position error |p_d - p| (m), the orientation error |log(R_d R^T)| (rad) and
/// whether the law found the sample singular (1) per sample; their maxima and final values,
/// and the count of singular samples.
template <class P>
class TaskReport {
 public:
  static constexpr int NJ = P::kInputs;

  TaskReport(const RunSpec& spec, TaskTarget<P> target)
      : target_(std::move(target)), signal_(spec.reference.template as_signal<NJ>()) {}

  [[nodiscard]] std::vector<std::string> columns() const {
    return {"task_x_m",
            "task_y_m",
            "task_z_m",
            "task_x_ref_m",
            "task_y_ref_m",
            "task_z_ref_m",
            "task_position_error_m",
            "task_orientation_error_rad",
            "task_singular"};
  }
  template <class C, class X>
  void sample(const C& c, double t, const X& /*x*/, const Vector<double, NJ>& q, double* cols) {
    const Placement<double> pose = target_.plant().task_frame(q).pose;
    const Placement<double> want = target_.at(t, signal_.at(t)).pose;
    const Vector<double, 6> e = pose_error(pose, want);
    const double ep = e.template head<3>().norm(), er = e.template tail<3>().norm();
    for (int i = 0; i < 3; ++i) {
      cols[i] = pose.p(i);
      cols[3 + i] = want.p(i);
    }
    cols[6] = ep;
    cols[7] = er;
    max_position_ = std::max(max_position_, ep);
    max_orientation_ = std::max(max_orientation_, er);
    final_position_ = ep;
    final_orientation_ = er;
    cols[8] = 0.0;
    if constexpr (requires { c.singular(); }) {
      if (c.singular()) {
        cols[8] = 1.0;
        ++singular_samples_;
      }
    }
  }
  template <class C>
  void finish(const C& /*c*/, nlohmann::json& m, std::ostream& text) const {
    m["max_position_error_m"] = max_position_;
    m["max_orientation_error_rad"] = max_orientation_;
    m["final_position_error_m"] = final_position_;
    m["final_orientation_error_rad"] = final_orientation_;
    m["singular_samples"] = singular_samples_;
    text << "  task frame: max |p_d - p| " << max_position_ << " m, max |log(R_d R^T)| "
         << max_orientation_ << " rad; final " << final_position_ << " m, " << final_orientation_
         << " rad; singular samples " << singular_samples_ << "\n";
  }

 private:
  TaskTarget<P> target_;
  ReferenceSignal<double, NJ> signal_;  ///< the run's joint reference
  double max_position_ = 0.0, max_orientation_ = 0.0;
  double final_position_ = 0.0, final_orientation_ = 0.0;
  long singular_samples_ = 0;
};

}  // namespace rtmanip::cli
