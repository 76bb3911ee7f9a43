#include "sim/tasks/formation_change_observer.h"

#include <string>

#include "core/error.h"
#include "sim/geometry.h"
#include "sim/tasks/formation_change.h"

namespace pse::sim {

FormationChangeObserver::FormationChangeObserver(int robots, bool discrete_wheels,
                                                 const FormationChangeOptions& options)
    : spec_(FormationChangeTask::MakeSpec(robots, discrete_wheels, options)), options_(options) {
  for (const Eigen::Vector2d& p0 : {Eigen::Vector2d(0.27, 0.1), Eigen::Vector2d(0.27, -0.1)}) {
    Eigen::Vector2d p = p0 * options.arena_scale;
    for (int q = 0; q < 4; ++q, p = Eigen::Vector2d(-p.y(), p.x())) obstacles_.push_back(p);
  }
}

Eigen::VectorXd FormationChangeObserver::DefaultGoals() const {
  Eigen::VectorXd goals(2 * spec_.num_agents);
  for (int i = 0; i < spec_.num_agents; ++i) goals.segment<2>(2 * i) = -spec_.agent_anchors[static_cast<size_t>(i)];
  return goals;
}

void FormationChangeObserver::ObserveRobot(int i, const RobotKinematics& kinematics, const Eigen::VectorXd& goals,
                                           float* out) const {
  const int n = spec_.num_agents;
  const auto& pos = kinematics.positions;
  if (static_cast<int>(pos.size()) != n || static_cast<int>(kinematics.headings.size()) != n ||
      goals.size() != 2 * n || (options_.observe_velocities && static_cast<int>(kinematics.velocities.size()) != n)) {
    throw Error("formation change: observing needs the poses" +
                std::string(options_.observe_velocities ? " and velocities" : "") + " and goals of all " +
                std::to_string(n) + " robots");
  }
  const Eigen::Vector2d& p = pos[static_cast<size_t>(i)];
  const Eigen::Vector2d& h = kinematics.headings[static_cast<size_t>(i)];
  int k = 0;
  // An offset as observed: the arena's (x, y), or the robot's (ahead, left).
  auto put = [&](const Eigen::Vector2d& d) {
    Put2(options_.body_frame ? Eigen::Vector2d(h.dot(d), h.x() * d.y() - h.y() * d.x()) : d, out, k);
  };
  Put2(h, out, k);
  put(obstacles_[static_cast<size_t>(ByDistance(obstacles_, p).front())] - p);
  put(Eigen::Vector2d(goals(2 * i), goals(2 * i + 1)) - p);
  if (options_.observe_centre) put(-p);
  const std::vector<int> nearest = ByDistance(pos, p, i);
  for (int r = 0; r < options_.observed_robots; ++r) put(pos[static_cast<size_t>(nearest[static_cast<size_t>(r)])] - p);
  for (int r = 0; options_.observe_velocities && r < options_.observed_robots; ++r) {
    put(kinematics.velocities[static_cast<size_t>(nearest[static_cast<size_t>(r)])] -
        kinematics.velocities[static_cast<size_t>(i)]);
  }
  if (k != spec_.obs_dim) {
    throw Error("formation change: observed " + std::to_string(k) + " values, the layout has " +
                std::to_string(spec_.obs_dim));
  }
}

void FormationChangeObserver::Observe(const RobotKinematics& kinematics, const Eigen::VectorXd& goals,
                                      Eigen::MatrixXf* obs) const {
  obs->resize(spec_.num_agents, spec_.obs_dim);
  Eigen::RowVectorXf row(spec_.obs_dim);
  for (int i = 0; i < spec_.num_agents; ++i) {
    ObserveRobot(i, kinematics, goals, row.data());
    obs->row(i) = row;
  }
}

}  // namespace pse::sim
