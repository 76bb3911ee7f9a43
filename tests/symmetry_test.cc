#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "core/error.h"
#include "symmetry/copy_novelty.h"
#include "symmetry/degree.h"
#include "symmetry/estimate_check.h"
#include "symmetry/group.h"

namespace pse::symmetry {
namespace {

Layout MixedLayout(int agents) {
  Layout l;
  l.agents = agents;
  l.agent_block = {Slot::kVec2, Slot::kScalar, Slot::kVec2, Slot::kPseudoScalar};
  l.shared = {Slot::kScalar, Slot::kVec2};
  return l;
}

Eigen::VectorXd RandomVector(int n, std::mt19937_64& rng) {
  std::normal_distribution<double> d;
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = d(rng);
  return v;
}

std::vector<GroupElement> AllElements(int agents) {
  std::vector<int> p(static_cast<size_t>(agents));
  std::iota(p.begin(), p.end(), 0);
  std::vector<GroupElement> out;
  do {
    for (int q = 0; q < 4; ++q) {
      out.emplace_back(q, p);
      out.emplace_back(q, p, true);  // The dihedral group's reflections.
    }
  } while (std::next_permutation(p.begin(), p.end()));
  return out;
}

// An image slot turns the way its pixels' offsets from the centre do: a
// quarter turn is numpy's rot90 (pixel (r, c) → (S−1−c, r)), and a lit pixel
// at offset d lands at g·d for every element, like a 2-D slot.
TEST(GroupTest, ImageSlotsTurnLikeTheOffsetsOfTheirPixels) {
  const int side = 7, centre = 3;
  const Layout image{0, {}, {Slot::kSquareImage}, side};
  ASSERT_EQ(image.size(), side * side);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(side * side);
  v(1 * side + 5) = 1;  // (r, c) = (1, 5).
  const Eigen::VectorXd turned = GroupElement::Rotation(1, 1).Apply(image, v);
  EXPECT_EQ(turned((side - 1 - 5) * side + 1), 1.0);
  EXPECT_EQ(turned.sum(), 1.0);
  for (const GroupElement& g : AllElements(1)) {
    for (int r = 0; r < side; ++r) {
      for (int c = 0; c < side; ++c) {
        Eigen::VectorXd one = Eigen::VectorXd::Zero(side * side);
        one(r * side + c) = 1;
        const Eigen::Vector2d d = g.Transform2(Eigen::Vector2d(r - centre, c - centre));
        const int to = static_cast<int>(d.x() + centre) * side + static_cast<int>(d.y() + centre);
        EXPECT_EQ(g.Apply(image, one)(to), 1.0) << g.ToString() << " pixel " << r << "," << c;
      }
    }
  }
}

TEST(GroupTest, EveryElementComposedWithItsInverseIsTheIdentityOnEveryLayout) {
  std::mt19937_64 rng(3);
  const std::vector<Layout> layouts = {MixedLayout(3), Layout{0, {}, {Slot::kVec2, Slot::kScalar}},
                                       Layout{3, {Slot::kScalar}, {}},
                                       Layout{3, {Slot::kSquareImage, Slot::kVec2}, {Slot::kSquareImage}, 5},
                                       Layout{3, {Slot::kSquareImage}, {}, 4}};
  for (const GroupElement& g : AllElements(3)) {
    const GroupElement e = g.Compose(g.Inverse());
    EXPECT_TRUE(e.is_identity()) << g.ToString();
    EXPECT_TRUE(g.Inverse().Compose(g).is_identity()) << g.ToString();
    for (const Layout& layout : layouts) {
      for (int trial = 0; trial < 5; ++trial) {
        const Eigen::VectorXd v = RandomVector(layout.size(), rng);
        EXPECT_EQ(g.Inverse().Apply(layout, g.Apply(layout, v)), v) << g.ToString();  // Exact.
      }
    }
  }
}

TEST(GroupTest, QuarterTurnToTheFourthIsTheIdentity) {
  const GroupElement r = GroupElement::Rotation(1, 3);
  const GroupElement r4 = r.Compose(r).Compose(r).Compose(r);
  EXPECT_TRUE(r4.is_identity());
  EXPECT_FALSE(r.Compose(r).is_identity());
  std::mt19937_64 rng(5);
  const Layout layout = MixedLayout(3);
  const Eigen::VectorXd v = RandomVector(layout.size(), rng);
  EXPECT_EQ(r.Apply(layout, r.Apply(layout, r.Apply(layout, r.Apply(layout, v)))), v);
}

TEST(GroupTest, ApplyIsAGroupAction) {
  std::mt19937_64 rng(9);
  const Layout layout = MixedLayout(3);
  const auto all = AllElements(3);
  for (int trial = 0; trial < 50; ++trial) {
    const GroupElement& g = all[rng() % all.size()];
    const GroupElement& h = all[rng() % all.size()];
    const Eigen::VectorXd v = RandomVector(layout.size(), rng);
    EXPECT_EQ(g.Compose(h).Apply(layout, v), g.Apply(layout, h.Apply(layout, v)));
  }
}

TEST(GroupTest, RotationAndPermutationActAsDeclared) {
  Layout layout;
  layout.agents = 2;
  layout.agent_block = {Slot::kVec2, Slot::kScalar};
  layout.shared = {Slot::kVec2};
  Eigen::VectorXd v(8);
  v << 1, 2, 7, 3, 4, 8, 5, 6;
  const GroupElement g(1, {1, 0});  // +90°, swap the agents.
  Eigen::VectorXd expected(8);
  expected << -4, 3, 8, -2, 1, 7, -6, 5;
  EXPECT_EQ(g.Apply(layout, v), expected);
}

TEST(GroupTest, DiscreteActionsPermuteAsMpeDirections) {
  ActionLayout a;
  a.kind = ActionKind::kDiscreteDirections;
  a.agents = 1;
  a.num_actions = 5;
  a.quarter_turn_map = {0, 3, 4, 2, 1};
  const GroupElement r = GroupElement::Rotation(1, 1);
  EXPECT_EQ(r.MapDiscreteAction(a, 1), 3);  // +x -> +y
  EXPECT_EQ(r.MapDiscreteAction(a, 3), 2);  // +y -> −x
  EXPECT_EQ(GroupElement::Rotation(2, 1).MapDiscreteAction(a, 1), 2);  // +x -> −x
  EXPECT_EQ(GroupElement::Rotation(3, 1).MapDiscreteAction(a, 4), 2);  // −y -> −x
  EXPECT_EQ(r.MapDiscreteAction(a, 0), 0);
}

TEST(GroupTest, ReflectionsActAsDeclared) {
  Layout layout{0, {}, {Slot::kVec2, Slot::kPseudoScalar, Slot::kScalar}};
  Eigen::VectorXd v(4);
  v << 1, 2, 3, 4;
  Eigen::VectorXd flipped(4), flip_rot90(4);
  flipped << 1, -2, -3, 4;    // y → −y; a yaw rate reverses; a distance stays.
  flip_rot90 << 2, 1, -3, 4;  // Then +90°: (1, −2) → (2, 1).
  EXPECT_EQ(GroupElement::Reflection(0, 1).Apply(layout, v), flipped);
  EXPECT_EQ(GroupElement::Reflection(1, 1).Apply(layout, v), flip_rot90);
  // F·R = R³·F, and every reflection is its own inverse.
  const GroupElement f = GroupElement::Reflection(0, 1), r = GroupElement::Rotation(1, 1);
  EXPECT_EQ(f.Compose(r).Apply(layout, v), GroupElement::Reflection(3, 1).Apply(layout, v));
  for (const GroupElement& g : NonIdentityElements(true, 1)) {
    if (g.reflected()) {
      EXPECT_TRUE(g.Compose(g).is_identity()) << g.Label();
    }
  }
  EXPECT_EQ(NonIdentityElements(true, 2).size(), 7u);
  EXPECT_EQ(NonIdentityElements(false, 2).size(), 3u);
  EXPECT_EQ(NonIdentityElements(true, 2)[4].Label(), "flip_rot90");
  // MPE directions (no-op, +x, −x, +y, −y) and differential-drive wheels.
  ActionLayout mpe{ActionKind::kDiscreteDirections, 1, 1, 5, {0, 3, 4, 2, 1}, {0, 1, 2, 4, 3}};
  EXPECT_EQ(f.MapDiscreteAction(mpe, 3), 4);                           // +y → −y
  EXPECT_EQ(f.MapDiscreteAction(mpe, 1), 1);                           // +x stays
  EXPECT_EQ(GroupElement::Reflection(1, 1).MapDiscreteAction(mpe, 1), 3);  // +x → +x → +y
  ActionLayout wheels{ActionKind::kBodyFrame, 1, 2, 0, {}, {}};
  Eigen::MatrixXf lr(1, 2);
  lr << 0.25f, -0.5f;
  EXPECT_EQ(f.ApplyActions(wheels, lr), (Eigen::MatrixXf(1, 2) << -0.5f, 0.25f).finished());
  EXPECT_EQ(r.ApplyActions(wheels, lr), lr);
}

TEST(GroupTest, RejectsBadInput) {
  EXPECT_THROW(GroupElement(1, {0, 0, 2}), pse::Error);
  const Layout layout = MixedLayout(3);
  EXPECT_THROW(GroupElement::Rotation(1, 3).Apply(layout, Eigen::VectorXd::Zero(3)), pse::Error);
  EXPECT_THROW(GroupElement::Rotation(1, 2).Apply(layout, Eigen::VectorXd::Zero(layout.size())), pse::Error);
}

// One agent's observation in the novelty tests: its position and its heading,
// both in the world frame.
Layout PositionHeading() {
  Layout l;
  l.shared = {Slot::kVec2, Slot::kVec2};  // A row layout: no agent blocks.
  return l;
}

// `states` states of 4 agents in a square: agent k at R^k·p with heading
// R^k·h, p and h drawn per state. A quarter turn maps agent k onto agent k+1.
Eigen::MatrixXf SquareFormations(int states, std::mt19937_64& rng) {
  std::normal_distribution<float> d;
  Eigen::MatrixXf rows(states * 4, 4);
  for (int s = 0; s < states; ++s) {
    Eigen::Vector2f p(d(rng), d(rng)), h(d(rng), d(rng));
    for (int k = 0; k < 4; ++k) {
      rows.row(s * 4 + k) << p.x(), p.y(), h.x(), h.y();
      p = Eigen::Vector2f(-p.y(), p.x());
      h = Eigen::Vector2f(-h.y(), h.x());
    }
  }
  return rows;
}

Eigen::MatrixXf GaussianRows(int rows, int cols, std::mt19937_64& rng) {
  std::normal_distribution<float> d;
  Eigen::MatrixXf m(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) m(i, j) = d(rng);
  return m;
}

TEST(CopyNoveltyTest, CopiesOfSymmetricStatesAreAlreadyInTheBatch) {
  std::mt19937_64 rng(3);
  const Eigen::MatrixXf batch = SquareFormations(100, rng), fresh = SquareFormations(50, rng);
  for (int q = 1; q < 4; ++q) {
    const CopyNovelty n = MeasureCopyNovelty(PositionHeading(), 4, batch, fresh, GroupElement::Rotation(q, 4));
    EXPECT_EQ(n.copy_distance, 0) << q;  // Quarter turns are exact: each copy is another agent's row.
    EXPECT_GT(n.fresh_distance, 0.05) << q;
    EXPECT_EQ(n.ratio(), 0) << q;
    EXPECT_EQ(n.same_state_share, 1) << q;
    EXPECT_EQ(n.copies, 400);
    EXPECT_EQ(n.fresh, 200);
  }
}

TEST(CopyNoveltyTest, CopiesOfIsotropicStatesAreAsNewAsFreshRows) {
  // Rows from a rotation-invariant distribution, no two alike: a copy is
  // distributed as a fresh row, so it is as far from the batch.
  for (uint64_t seed : {1, 2, 3}) {
    std::mt19937_64 rng(seed);
    const Eigen::MatrixXf batch = GaussianRows(1600, 4, rng), fresh = GaussianRows(800, 4, rng);
    const CopyNovelty n = MeasureCopyNovelty(PositionHeading(), 2, batch, fresh, GroupElement::Rotation(1, 2));
    EXPECT_GT(n.ratio(), 0.85) << seed;
    EXPECT_LT(n.ratio(), 1.15) << seed;
    EXPECT_LT(n.same_state_share, 0.02) << seed;  // One state's other agent of 1,600 rows.
    // The same rows in square formations: nothing new.
    const Eigen::MatrixXf square = SquareFormations(400, rng), square_fresh = SquareFormations(200, rng);
    EXPECT_EQ(MeasureCopyNovelty(PositionHeading(), 4, square, square_fresh, GroupElement::Rotation(1, 4)).ratio(), 0);
  }
}

TEST(CopyNoveltyTest, AnInvariantObservationCopiesToItself) {
  Layout scalars;
  scalars.shared = {Slot::kScalar, Slot::kScalar};
  std::mt19937_64 rng(5);
  const Eigen::MatrixXf batch = GaussianRows(60, 2, rng), fresh = GaussianRows(30, 2, rng);
  const CopyNovelty n = MeasureCopyNovelty(scalars, 3, batch, fresh, GroupElement::Rotation(2, 3), /*stride=*/2);
  EXPECT_EQ(n.copy_distance, 0);
  EXPECT_EQ(n.copies, 30);  // Every second of 20 states, 3 agents each.
  EXPECT_EQ(n.fresh, 15);
  // Fresh rows the batch holds give no scale: the ratio is not a number, not "nothing new".
  EXPECT_TRUE(std::isnan(MeasureCopyNovelty(scalars, 3, batch, batch, GroupElement::Rotation(1, 3)).ratio()));
}

TEST(CopyNoveltyTest, RejectsShapesThatDoNotMatch) {
  std::mt19937_64 rng(7);
  const Eigen::MatrixXf rows = GaussianRows(8, 4, rng);
  const GroupElement g = GroupElement::Rotation(1, 2);
  EXPECT_THROW(MeasureCopyNovelty(PositionHeading(), 2, GaussianRows(7, 4, rng), rows, g), Error);  // Not whole states.
  EXPECT_THROW(MeasureCopyNovelty(PositionHeading(), 2, rows, GaussianRows(8, 3, rng), g), Error);  // Wrong width.
  EXPECT_THROW(MeasureCopyNovelty(PositionHeading(), 4, rows, rows, g), Error);  // The element's agents.
  EXPECT_THROW(MeasureCopyNovelty(PositionHeading(), 2, rows, rows, g, 0), Error);
}

TEST(DegreeTest, MatchesEquationThree) {
  Eigen::VectorXd a(2), b(2);
  a << 1, 0;
  b << 0, 1;
  EXPECT_DOUBLE_EQ(SymmetryDegree(a, a), 1.0);
  EXPECT_DOUBLE_EQ(SymmetryDegree(a, b), 1.0 - 0.5 * 2.0 / 2.0);
  EXPECT_DOUBLE_EQ(SymmetryDegree(a, -a), 0.0);
  EXPECT_DOUBLE_EQ(SymmetryDegree(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)), 1.0);
}

TEST(DegreeTest, MmdIsZeroForOneSampleAndPositiveForShiftedOnes) {
  std::mt19937_64 rng(1);
  Eigen::MatrixXd x(20, 2), y(20, 2);
  std::normal_distribution<double> d;
  for (int i = 0; i < 20; ++i) {
    x.row(i) << d(rng), d(rng);
    y.row(i) << d(rng) + 3, d(rng);
  }
  EXPECT_GT(GaussianMmd2(x, y, 1.0), 0.5);
  EXPECT_LT(GaussianMmd2(x, x, 1.0), 1e-12);
  EXPECT_DOUBLE_EQ(Proposition1Bound(0.1, 0.2, 0.9), 0.1 / 0.1 + 0.9 * 0.2 / 0.1);
  // γ = 1 (a valid config): no NaN on the gauge.
  EXPECT_EQ(Proposition1Bound(0.1, 0.2, 1.0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(Proposition1Bound(0.0, 0.0, 1.0), 0.0);
}

}  // namespace
}  // namespace pse::symmetry

namespace pse::symmetry {
namespace {

TEST(EstimateCheckTest, NanOrOutOfRangeCoefficientsAreRefusedWithTheField) {
  proto::SymmetryEstimate e;
  e.set_d_mean(0.9);
  e.set_lambda_augment(0.5);
  e.set_lambda_loss(0.6);
  proto::GroupElementEstimate* g = e.add_per_element();
  g->set_quarter_turns(2);
  g->set_d_mean(0.8);
  g->set_lambda_augment(0.4);
  std::string detail;
  EXPECT_EQ(CheckEstimate(e, &detail), "");
  proto::SymmetryEstimate bad = e;
  bad.set_lambda_loss(std::nan(""));
  EXPECT_EQ(CheckEstimate(bad, &detail), "bad_lambda");
  EXPECT_NE(detail.find("lambda_loss"), std::string::npos) << detail;
  bad = e;
  bad.set_d_mean(1.5);
  EXPECT_EQ(CheckEstimate(bad, &detail), "bad_degree");
  bad = e;
  bad.mutable_per_element(0)->set_lambda_augment(-0.1);
  EXPECT_EQ(CheckEstimate(bad, &detail), "bad_element");
  EXPECT_NE(detail.find("element 2"), std::string::npos) << detail;
  bad = e;
  bad.mutable_per_element(0)->set_quarter_turns(7);
  EXPECT_EQ(CheckEstimate(bad, &detail), "bad_element");
  // Unset, D reads 0, which is in range: an empty message would switch PSE off.
  EXPECT_EQ(CheckEstimate(proto::SymmetryEstimate(), &detail), "no_degree");
  EXPECT_NE(detail.find("d_mean"), std::string::npos) << detail;
  bad = e;
  bad.mutable_per_element(0)->clear_d_mean();
  EXPECT_EQ(CheckEstimate(bad, &detail), "no_degree");
  EXPECT_NE(detail.find("element 2 d_mean"), std::string::npos) << detail;
}

}  // namespace
}  // namespace pse::symmetry
