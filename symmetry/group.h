// Elements of the symmetry group D4 × S_N (C4 × S_N without reflections) and
// their action on vectors.
//
// g = (spatial part R^q·F^r: the reflection F: y → −y if r, then a rotation by
// 90°·q about the arena centre; agent permutation σ): agent i's block moves to
// position σ(i) and every 2-D slot is reflected and rotated. The spatial part
// and the permutation commute; F·R^q = R^{−q}·F. Square-image slots turn
// and mirror their pixels (layout.h). Quarter turns and the reflection are
// exact in floating point (swaps, sign flips and pixel moves).
// Thread-compatible.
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
  // The reflection y → −y followed by `quarter_turns` (identity permutation).
  static GroupElement Reflection(int quarter_turns, int agents);
  // Throws pse::Error if `permutation` is not a permutation of 0..N−1.
  GroupElement(int quarter_turns, std::vector<int> permutation, bool reflected = false);

  int quarter_turns() const { return quarter_turns_; }    // In 0..3.
  bool reflected() const { return reflected_; }           // y → −y before the rotation.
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

  // The image of one discrete action index under the spatial part.
  int MapDiscreteAction(const ActionLayout& layout, int action) const;

  // One world-frame 2-D vector under the spatial part (reflect, then rotate).
  Eigen::Vector2d Transform2(const Eigen::Vector2d& v) const;

  // The same spatial part with the identity permutation of `agents`.
  GroupElement SpatialPart(int agents) const;

  std::string ToString() const;  // "rot90 flip perm[1,0,2]".
  std::string Label() const;     // The spatial part: "rot90", "flip", "flip_rot90", …

 private:
  int quarter_turns_ = 0;
  std::vector<int> permutation_;
  bool reflected_ = false;
};

// The non-identity spatial elements of C4 (the three rotations) or D4 (then
// the four reflections F, R·F, R²·F, R³·F), identity permutation. Learners
// and the quantifier index per-element D and λ in this order.
std::vector<GroupElement> NonIdentityElements(bool dihedral, int agents);

}  // namespace pse::symmetry
