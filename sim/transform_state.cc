#include "sim/transform_state.h"

#include "core/error.h"

namespace pse::sim {
namespace {

constexpr int kBodyScalars = 18;

// Rotates one body's 18 scalars: origin xy, every basis column's xy (Rz·B),
// linear and angular velocity xy.
void RotateBody(const symmetry::GroupElement& g, const float* in, float* out) {
  auto rot = [&g](float x, float y, float* ox, float* oy) {
    const Eigen::Vector2d r = g.Rotate(Eigen::Vector2d(x, y));
    *ox = static_cast<float>(r.x());
    *oy = static_cast<float>(r.y());
  };
  for (int k = 0; k < kBodyScalars; ++k) out[k] = in[k];
  rot(in[0], in[1], &out[0], &out[1]);
  for (int c = 0; c < 3; ++c) rot(in[3 + c], in[6 + c], &out[3 + c], &out[6 + c]);  // Rows 0 and 1 of column c.
  rot(in[12], in[13], &out[12], &out[13]);
  rot(in[15], in[16], &out[15], &out[16]);
}

}  // namespace

proto::SimStateData TransformSimState(const TaskSpec& spec, const symmetry::GroupElement& g,
                                      const proto::SimStateData& state) {
  const int bodies = static_cast<int>(state.num_bodies());
  if (state.bodies_size() != bodies * kBodyScalars || bodies < spec.num_agents) {
    throw Error("sim: malformed saved state for " + spec.name);
  }
  if (g.agents() != spec.num_agents) throw Error("sim: group element for the wrong number of agents");
  proto::SimStateData out = state;
  for (int b = 0; b < bodies; ++b) {
    const int to = b < spec.num_agents ? g.permutation()[static_cast<size_t>(b)] : b;
    RotateBody(g, state.bodies().data() + b * kBodyScalars, out.mutable_bodies()->mutable_data() + to * kBodyScalars);
  }
  if (state.points_size() > 0) {
    Eigen::VectorXd points(state.points_size());
    for (int k = 0; k < state.points_size(); ++k) points(k) = state.points(k);
    const Eigen::VectorXd moved = g.Apply(spec.points_layout, points);
    for (int k = 0; k < state.points_size(); ++k) out.set_points(k, moved(k));
  }
  return out;
}

}  // namespace pse::sim
