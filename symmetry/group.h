// Elements of the symmetry group C4 × S_N and their action on vectors.
//
// g = (rotation by 90°·quarter_turns about the arena centre, agent permutation
// σ): agent i's block moves to position σ(i) and every 2-D slot rotates.
// Rotation and permutation commute, so g·h = (q_g + q_h, σ_g ∘ σ_h). Quarter
// turns are exact in floating point (swaps and sign flips). Thread-compatible.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "symmetry/layout.h"

namespace pse::symmetry {

class GroupElement {
 public:
  // The identity for `agents` agents.
  static GroupElement Identity(int agents);
  // A pure rotation (identity permutation).
  static GroupElement Rotation(int quarter_turns, int agents);
  // Throws pse::Error if `permutation` is not a permutation of 0..N−1.
  GroupElement(int quarter_turns, std::vector<int> permutation);

  int quarter_turns() const { return quarter_turns_; }    // In 0..3.
  const std::vector<int>& permutation() const { return permutation_; }  // i -> σ(i).
  int agents() const { return static_cast<int>(permutation_.size()); }
  bool is_identity() const;

  GroupElement Compose(const GroupElement& h) const;  // this ∘ h: apply h first.
  GroupElement Inverse() const;

  // g·v for a vector with layout `layout` (agents must match, or be 0 there).
  Eigen::VectorXf Apply(const Layout& layout, const Eigen::Ref<const Eigen::VectorXf>& v) const;
  Eigen::VectorXd Apply(const Layout& layout, const Eigen::Ref<const Eigen::VectorXd>& v) const;

  // g·o for per-agent observations: rows are agents (N × obs_dim), each row with
  // layout `row_layout` (agents = 0); row i moves to row σ(i) and rotates.
  Eigen::MatrixXf ApplyRows(const Layout& row_layout, const Eigen::Ref<const Eigen::MatrixXf>& rows) const;

  // g·a for joint actions: rows are agents (N × dim).
  Eigen::MatrixXf ApplyActions(const ActionLayout& layout, const Eigen::Ref<const Eigen::MatrixXf>& actions) const;

  // The image of one discrete action index under the rotation part.
  int RotateDiscreteAction(const ActionLayout& layout, int action) const;

  // Rotates one 2-D vector by the rotation part.
  Eigen::Vector2d Rotate(const Eigen::Vector2d& v) const;

  std::string ToString() const;  // "rot90×1 perm[1,0,2]".

 private:
  int quarter_turns_ = 0;
  std::vector<int> permutation_;
};

// The three non-identity rotations (90°, 180°, 270°) with identity permutation.
std::vector<GroupElement> NonIdentityRotations(int agents);

}  // namespace pse::symmetry
