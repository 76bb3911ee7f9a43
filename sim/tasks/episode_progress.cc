#include "sim/tasks/episode_progress.h"

#include "sim/task_specs.h"

namespace pse::sim {

EpisodeProgressTask::EpisodeProgressTask(std::shared_ptr<const Task> inner)
    : inner_(std::move(inner)), spec_(inner_->spec()) {
  AppendEpisodeProgress(&spec_);
}

void EpisodeProgressTask::State(const World& world, const TaskPoints& points, Eigen::VectorXf* state) const {
  Eigen::VectorXf inner;
  inner_->State(world, points, &inner);
  state->resize(spec_.state_dim);
  state->head(inner.size()) = inner;
  (*state)(spec_.state_dim - 1) = 0.f;
}

}  // namespace pse::sim
