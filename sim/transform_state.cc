#include "sim/transform_state.h"

#include "core/error.h"

namespace pse::sim {
namespace {

constexpr int kBodyScalars = 18;

// Transforms one body's 18 scalars by g's spatial part S = R^q·F^r: origin
// S·p, basis S·B·F^r (a reflected body frame stays a proper rotation: for a
// body turning about z, heading θ → −θ), linear velocity S·v, angular
// velocity det(S)·S·ω (a pseudo-vector). Layout: origin xyz, basis rows
// 0..2 (row-major), linear then angular velocity xyz.
void TransformBody(const symmetry::GroupElement& g, const float* in, float* out) {
  auto apply = [&g](float x, float y, float* ox, float* oy) {
    const Eigen::Vector2d r = g.Transform2(Eigen::Vector2d(x, y));
    *ox = static_cast<float>(r.x());
    *oy = static_cast<float>(r.y());
  };
  float body[kBodyScalars];
  for (int k = 0; k < kBodyScalars; ++k) body[k] = in[k];
  if (g.reflected()) {
    for (int r = 0; r < 3; ++r) body[3 + 3 * r + 1] = -body[3 + 3 * r + 1];  // B·F: negate the basis' column 1.
    for (int k : {15, 16, 17}) body[k] = -body[k];                          // det(F) = −1 on ω.
  }
  for (int k = 0; k < kBodyScalars; ++k) out[k] = body[k];
  apply(body[0], body[1], &out[0], &out[1]);
  for (int c = 0; c < 3; ++c) apply(body[3 + c], body[6 + c], &out[3 + c], &out[6 + c]);  // Rows 0 and 1 of column c.
  apply(body[12], body[13], &out[12], &out[13]);
  apply(body[15], body[16], &out[15], &out[16]);
}

}  // namespace

proto::SimStateData TransformSimState(const TaskSpec& spec, const symmetry::GroupElement& g,
                                      const proto::SimStateData& state) {
  const int bodies = static_cast<int>(state.num_bodies());
  if (state.bodies_size() != bodies * kBodyScalars || (!spec.grid_world && bodies < spec.num_agents)) {
    throw Error("sim: malformed saved state for " + spec.name);
  }
  if (g.agents() != spec.num_agents) throw Error("sim: group element for the wrong number of agents");
  proto::SimStateData out = state;
  for (int b = 0; b < bodies; ++b) {
    const int to = b < spec.num_agents ? g.permutation()[static_cast<size_t>(b)] : b;
    TransformBody(g, state.bodies().data() + b * kBodyScalars, out.mutable_bodies()->mutable_data() + to * kBodyScalars);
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
