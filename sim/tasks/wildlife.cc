#include "sim/tasks/wildlife.h"

#include <cmath>
#include <cstdlib>

#include "core/error.h"

namespace pse::sim {
namespace {

// Action index → cell displacement (x, y): stay, +x, +y, −x, −y.
constexpr int kMoves[5][2] = {{0, 0}, {1, 0}, {0, 1}, {-1, 0}, {0, -1}};

// 3×3 glyphs, row-major: the drone's "+" and the poacher's "×".
constexpr float kDroneGlyph[9] = {0, 1, 0, 1, 1, 1, 0, 1, 0};
constexpr float kPoacherGlyph[9] = {1, 0, 1, 0, 1, 0, 1, 0, 1};

struct Cell {
  int x = 0, y = 0;
  bool operator==(const Cell& o) const { return x == o.x && y == o.y; }
};

Cell CellAt(const TaskPoints& points, int k) {
  return {static_cast<int>(points(2 * k)), static_cast<int>(points(2 * k + 1))};
}

void SetCell(TaskPoints& points, int k, Cell c) {
  points(2 * k) = c.x;
  points(2 * k + 1) = c.y;
}

}  // namespace

WildlifeTask::WildlifeTask(int grid_size, GridSlip slip, int drones)
    : spec_(MakeSpec(grid_size, drones)), slip_(slip), half_((grid_size - 1) / 2) {}

int WildlifeTask::Wrap(int v) const {
  const int n = spec_.grid_size;
  return ((v + half_) % n + n) % n - half_;
}

void WildlifeTask::Reset(World&, TaskPoints& points, std::mt19937_64& rng) const {
  const int n = spec_.grid_size, entities = spec_.num_agents + 1;
  points.resize(2 * entities);
  std::uniform_int_distribution<int> pick(0, n * n - 1);
  std::vector<int> taken;
  while (static_cast<int>(taken.size()) < entities) {  // Distinct cells, uniformly.
    const int c = pick(rng);
    bool fresh = true;
    for (int t : taken) fresh &= t != c;
    if (!fresh) continue;
    SetCell(points, static_cast<int>(taken.size()), {c / n - half_, c % n - half_});
    taken.push_back(c);
  }
}

void WildlifeTask::ApplyActions(World&, const TaskPoints&, const Eigen::MatrixXf&) const {
  throw Error("sim: wildlife is a grid world (GridStep)");
}

bool WildlifeTask::Rewards(const World&, const TaskPoints&, const std::vector<Eigen::Vector2d>&, Eigen::VectorXf*,
                           StepInfo*) const {
  throw Error("sim: wildlife is a grid world (GridStep)");
}

bool WildlifeTask::GridStep(TaskPoints& points, const Eigen::MatrixXf& actions, double level, std::mt19937_64& rng,
                            const symmetry::GroupElement* carrier, Eigen::VectorXf* rewards, StepInfo* info) const {
  const int drones = spec_.num_agents;
  // Every draw happens every step, whatever the outcome, so that a twin with
  // the same seed stays in step: the poacher's move, then one slip per drone.
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double poacher_draw = u(rng);
  std::vector<double> slip_draw(static_cast<size_t>(drones));
  for (double& d : slip_draw) d = u(rng);
  int poacher_action =
      poacher_draw < kPoacherStay ? 0 : std::min(4, 1 + static_cast<int>((poacher_draw - kPoacherStay) / ((1 - kPoacherStay) / 4)));
  if (carrier != nullptr) {
    // The twin's poacher makes the carried move; drone σ(i) takes drone i's
    // slip draw. The slip's +x belongs to the world: it stays.
    poacher_action = carrier->MapDiscreteAction(spec_.action, poacher_action);
    std::vector<double> carried(slip_draw.size());
    for (int i = 0; i < drones; ++i) carried[static_cast<size_t>(carrier->permutation()[static_cast<size_t>(i)])] = slip_draw[static_cast<size_t>(i)];
    slip_draw = carried;
  }
  const double slip = std::min(1.0, kSlipPerLevel * level);

  std::vector<Cell> before(static_cast<size_t>(drones)), next(static_cast<size_t>(drones));
  for (int i = 0; i < drones; ++i) {
    const Cell c = CellAt(points, i);
    const bool slipped = slip_draw[static_cast<size_t>(i)] < slip;
    const int a = slipped && slip_ == GridSlip::kReplace ? 1 : static_cast<int>(actions(i, 0));  // 1: +x.
    Cell t{Wrap(c.x + kMoves[a][0]), Wrap(c.y + kMoves[a][1])};
    if (slipped && slip_ == GridSlip::kDrift) t.x = Wrap(t.x + 1);
    before[static_cast<size_t>(i)] = c;
    next[static_cast<size_t>(i)] = t;
  }
  // Drones meeting on one cell all stay (no re-check after reverting).
  std::vector<bool> collided(static_cast<size_t>(drones), false);
  for (int i = 0; i < drones; ++i)
    for (int j = 0; j < drones; ++j)
      if (i != j && next[static_cast<size_t>(i)] == next[static_cast<size_t>(j)]) collided[static_cast<size_t>(i)] = true;
  int colliders = 0;
  for (int i = 0; i < drones; ++i) {
    if (!collided[static_cast<size_t>(i)]) continue;
    next[static_cast<size_t>(i)] = before[static_cast<size_t>(i)];
    ++colliders;
  }

  // The trap is judged against the cell the poacher was seen on.
  const Cell poacher = CellAt(points, drones);
  int landers = 0, lander = -1, assistants = 0;
  for (int i = 0; i < drones; ++i) {
    if (next[static_cast<size_t>(i)] == poacher) {
      ++landers;
      lander = i;
    }
  }
  if (landers != 1) lander = -1;
  for (int i = 0; i < drones; ++i) {
    const Cell c = next[static_cast<size_t>(i)];
    if (i == lander || collided[static_cast<size_t>(i)]) continue;
    if (std::abs(c.x - poacher.x) + std::abs(c.y - poacher.y) == 1) ++assistants;  // Unwrapped, as the reference.
  }
  const bool trapped = lander >= 0 && assistants > 0;
  double team = kStepReward;
  if (trapped) team += 1 + assistants;

  for (int i = 0; i < drones; ++i) SetCell(points, i, next[static_cast<size_t>(i)]);
  SetCell(points, drones, {Wrap(poacher.x + kMoves[poacher_action][0]), Wrap(poacher.y + kMoves[poacher_action][1])});
  rewards->setConstant(drones, static_cast<float>(team));
  *info = StepInfo{};
  info->team_reward = team;
  info->collisions = colliders;
  info->success = trapped;
  return trapped;
}

void WildlifeTask::CheckPoints(const TaskPoints& points) const {
  if (points.size() != spec_.points_layout.size()) throw Error("sim: wildlife state has the wrong number of cells");
  for (int k = 0; k < points.size(); ++k) {
    const double v = points(k);
    if (!(std::abs(v) <= half_) || v != std::floor(v)) {
      throw Error("sim: wildlife cell coordinate " + std::to_string(v) + " is not a cell of the " +
                  std::to_string(spec_.grid_size) + "×" + std::to_string(spec_.grid_size) + " grid");
    }
  }
}

void WildlifeTask::DrawObservation(const TaskPoints& points, int drone, float* row) const {
  const int side = 3 * spec_.grid_size;
  std::fill(row, row + side * side, 0.0f);
  auto draw = [&](int cx, int cy, const float* glyph) {  // Block of cell (cx, cy), image coordinates.
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) row[(3 * cx + r) * side + 3 * cy + c] = glyph[3 * r + c];
  };
  const Cell self = CellAt(points, drone), poacher = CellAt(points, spec_.num_agents);
  draw(half_, half_, kDroneGlyph);
  draw(half_ + Wrap(poacher.x - self.x), half_ + Wrap(poacher.y - self.y), kPoacherGlyph);  // Drawn last: on top.
  row[side * side] = static_cast<float>(self.x);
  row[side * side + 1] = static_cast<float>(self.y);
}

void WildlifeTask::Observe(const World&, const TaskPoints& points, Eigen::MatrixXf* obs) const {
  // Drawn into row-major rows (each drone's observation contiguous), then
  // copied into the column-major result.
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows(spec_.num_agents, spec_.obs_dim);
  for (int i = 0; i < spec_.num_agents; ++i) DrawObservation(points, i, rows.row(i).data());
  *obs = rows;
}

void WildlifeTask::State(const World&, const TaskPoints& points, Eigen::VectorXf* state) const {
  state->resize(spec_.state_dim);
  for (int i = 0; i < spec_.num_agents; ++i) DrawObservation(points, i, state->data() + i * spec_.obs_dim);
}

Eigen::MatrixXf WildlifeTask::ScriptedActions(const World&, const TaskPoints& points) const {
  // Every drone heads for the poacher along its longer toroidal offset.
  Eigen::MatrixXf a(spec_.num_agents, 1);
  const Cell poacher = CellAt(points, spec_.num_agents);
  for (int i = 0; i < spec_.num_agents; ++i) {
    const Cell c = CellAt(points, i);
    const int dx = Wrap(poacher.x - c.x), dy = Wrap(poacher.y - c.y);
    int action = 0;
    if (dx != 0 && std::abs(dx) >= std::abs(dy)) action = dx > 0 ? 1 : 3;
    else if (dy != 0) action = dy > 0 ? 2 : 4;
    a(i, 0) = static_cast<float>(action);
  }
  return a;
}

}  // namespace pse::sim
