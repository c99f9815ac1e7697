// The arm's stick figure (arm_figure.hpp) from the serial arm's forward kinematics.
#include "arm_figure.hpp"

#include <cmath>
#include <type_traits>
#include <variant>

#include "rigid_body.hpp"
#include "rtmanip/models/serial_arm_kinematics.hpp"

namespace rtmanip::cli {

ArmFigure arm_figure(const io::Scenario& sc, const PreparedModel& model,
                     const std::vector<double>& q) {
  const std::size_t n = static_cast<std::size_t>(model.joints());
  if (n == 0 || q.size() % n != 0)
    throw io::ScenarioError("q", 0, "",
                            "give the joint angles row by row, " + std::to_string(n) + " per row");
  for (double v : q)
    if (!std::isfinite(v)) throw io::ScenarioError("q", 0, "", "the joint angles must be finite");
  ArmFigure fig;
  const bool drawn = with_serial_arm(model, [&](const auto& p, const auto& arm) {
    constexpr int N = std::decay_t<decltype(arm)>::kInputs;
    fig.points.emplace_back("base");
    for (const std::string& link : model.link_names)
      if (fig.points.size() < static_cast<std::size_t>(N) + 1) fig.points.push_back(link);
    fig.points.emplace_back("tip");
    SerialArmData<N, double> data;
    const std::size_t rows = q.size() / n;
    fig.xyz.reserve(rows * fig.points.size() * 3);
    for (std::size_t r = 0; r < rows; ++r) {
      const Vector<double, N> qr = Eigen::Map<const Vector<double, N>>(q.data() + r * n);
      forward_kinematics(arm.model(), data, qr);
      for (int i = 0; i < 3; ++i) fig.xyz.push_back(0.0);
      for (int k = 0; k < N; ++k)
        for (int i = 0; i < 3; ++i)
          fig.xyz.push_back(data.link_frames[static_cast<std::size_t>(k)].p(i));
      for (int i = 0; i < 3; ++i) fig.xyz.push_back(data.tip_frame.p(i));
    }
    if constexpr (requires { p.contact().planes; }) {
      for (int k = 0; k < p.contact().plane_count; ++k) {
        const auto& pl = p.contact().planes[static_cast<std::size_t>(k)];
        fig.planes.push_back(
            {{pl.point(0), pl.point(1), pl.point(2)}, {pl.normal(0), pl.normal(1), pl.normal(2)}});
      }
    }
  });
  if (!drawn)
    sc.model.fail("type",
                  "drawing the arm needs an arm with a task frame; " + model.type + " has none");
  return fig;
}

}  // namespace rtmanip::cli
