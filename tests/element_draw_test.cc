// How a learner picks the group elements of one update (learner/pse/element_draw.h).
#include "learner/pse/element_draw.h"

#include <gtest/gtest.h>

#include <set>

#include "core/error.h"

namespace pse::learner {
namespace {

std::vector<symmetry::GroupElement> D4() { return symmetry::NonIdentityElements(true, 1); }

symmetry::Lambdas PerElement(std::vector<double> augment, std::vector<double> loss) {
  symmetry::Lambdas l = symmetry::Lambdas::Same(0.5, 0.5);
  l.element_augment = std::move(augment);
  l.element_loss = std::move(loss);
  return l;
}

TEST(ElementDrawTest, OneUniformDrawReadsTheStreamAsItAlwaysDid) {
  // r ~ U[0, 1], then g = rng() % n: committed runs must replay bit for bit.
  const auto elements = D4();
  const symmetry::Lambdas lambdas = symmetry::Lambdas::Same(0.6, 0.3);
  std::mt19937_64 rng(11), expected(11);
  for (int i = 0; i < 50; ++i) {
    const SymmetryDraw d = DrawSymmetry(elements, lambdas, DrawParams{}, rng);
    const double r = std::uniform_real_distribution<double>(0.0, 1.0)(expected);
    const size_t g = static_cast<size_t>(expected() % elements.size());
    EXPECT_EQ(d.element, g);
    EXPECT_EQ(d.augment, r < 0.6);
    EXPECT_EQ(d.loss_weight, 0.3);
  }
  EXPECT_EQ(rng(), expected());
}

TEST(ElementDrawTest, WeightedDrawsOnlyTheElementsInC1AndShareEveryDrawAmongThem) {
  const auto elements = D4();
  // Only flip (index 3) and flip_rot90 (index 4) have λ: 1 and 0.25.
  const symmetry::Lambdas lambdas = PerElement({0, 0, 0, 1, 0.25, 0, 0}, {0, 0, 0, 0.5, 0.125, 0, 0});
  DrawParams params;
  params.by_lambda = true;
  std::mt19937_64 rng(3);
  int flips = 0, augmented = 0;
  const int draws = 4000;
  for (int i = 0; i < draws; ++i) {
    const SymmetryDraw d = DrawSymmetry(elements, lambdas, params, rng);
    ASSERT_TRUE(d.element == 3 || d.element == 4) << d.element;
    flips += d.element == 3;
    augmented += d.augment;
    EXPECT_EQ(d.loss_weight, d.element == 3 ? 0.5 : 0.125);
  }
  // P(flip) = 1 / 1.25 = 0.8; P(augment) = 0.8·1 + 0.2·0.25 = 0.85.
  EXPECT_NEAR(flips / double(draws), 0.8, 0.03);
  EXPECT_NEAR(augmented / double(draws), 0.85, 0.03);
}

TEST(ElementDrawTest, EachSampleTakesACopyDrawnByLambdaWithProbabilityLambda) {
  // flip (index 3) λ1 1, rot90 (index 0) λ1 0.25, the rest 0: a sample takes
  // flip with P = 0.8·1, rot90 with P = 0.2·0.25, and stays itself otherwise.
  const symmetry::Lambdas lambdas = PerElement({0.25, 0, 0, 1, 0, 0, 0}, std::vector<double>(7, 0.9));
  std::mt19937_64 rng(4);
  const int samples = 20000;
  const std::vector<int> picks = DrawSampleElements(lambdas, 7, samples, rng);
  ASSERT_EQ(picks.size(), static_cast<size_t>(samples));
  int flip = 0, rot90 = 0, itself = 0;
  for (int p : picks) {
    ASSERT_TRUE(p == 0 || p == 1 || p == 4) << p;  // 1-based; λ2 alone never replaces.
    flip += p == 4, rot90 += p == 1, itself += p == 0;
  }
  EXPECT_NEAR(flip / double(samples), 0.8, 0.015);
  EXPECT_NEAR(rot90 / double(samples), 0.05, 0.006);
  EXPECT_NEAR(itself / double(samples), 0.15, 0.012);
  // No λ1 anywhere: every sample itself, and the stream does not move.
  std::mt19937_64 a(9), b(9);
  const std::vector<int> none = DrawSampleElements(PerElement(std::vector<double>(7, 0), {}), 7, 50, a);
  EXPECT_EQ(none, std::vector<int>(50, 0));
  EXPECT_EQ(a(), b());
  // One λ for all (per_element_lambda off): uniform over the elements.
  std::mt19937_64 c(2);
  std::vector<int> counts(8, 0);
  for (int p : DrawSampleElements(symmetry::Lambdas::Same(1, 0), 7, 7000, c)) ++counts[static_cast<size_t>(p)];
  EXPECT_EQ(counts[0], 0);
  for (int k = 1; k <= 7; ++k) EXPECT_NEAR(counts[static_cast<size_t>(k)], 1000, 120) << k;
}

TEST(ElementDrawTest, WeightedDrawWithoutAnyLambdaDrawsNothing) {
  DrawParams params;
  params.by_lambda = true;
  params.copies = 0;
  std::mt19937_64 rng(5);
  const symmetry::Lambdas none = PerElement(std::vector<double>(7, 0), std::vector<double>(7, 0));
  EXPECT_TRUE(DrawSymmetries(D4(), none, params, rng).empty());
  const SymmetryDraw d = DrawSymmetry(D4(), none, params, rng);
  EXPECT_FALSE(d.transformed());
  // Consistency alone (λ1 = 0 everywhere) still draws by λ2.
  const symmetry::Lambdas loss_only = PerElement(std::vector<double>(7, 0), {0, 0.4, 0, 0, 0, 0, 0});
  const auto draws = DrawSymmetries(D4(), loss_only, params, rng);
  ASSERT_EQ(draws.size(), 1u);
  EXPECT_EQ(draws[0].element, 1u);
  EXPECT_FALSE(draws[0].augment);
  EXPECT_EQ(draws[0].loss_weight, 0.4);
}

TEST(ElementDrawTest, CopiesAreDistinctAndZeroMeansEveryDrawableElement) {
  std::mt19937_64 rng(9);
  DrawParams params;
  params.copies = 3;
  for (int i = 0; i < 20; ++i) {
    const auto draws = DrawSymmetries(D4(), symmetry::Lambdas::Same(1, 1), params, rng);
    ASSERT_EQ(draws.size(), 3u);
    std::set<size_t> seen;
    for (const SymmetryDraw& d : draws) seen.insert(d.element);
    EXPECT_EQ(seen.size(), 3u);
  }
  params.copies = 0;
  std::set<size_t> all;
  for (const SymmetryDraw& d : DrawSymmetries(D4(), symmetry::Lambdas::Same(1, 1), params, rng)) all.insert(d.element);
  EXPECT_EQ(all, (std::set<size_t>{0, 1, 2, 3, 4, 5, 6}));
  params.by_lambda = true;
  const symmetry::Lambdas two = PerElement({0, 0.9, 0, 0.9, 0, 0, 0}, {0, 0.5, 0, 0.5, 0, 0, 0});
  std::set<size_t> used;
  for (const SymmetryDraw& d : DrawSymmetries(D4(), two, params, rng)) used.insert(d.element);
  EXPECT_EQ(used, (std::set<size_t>{1, 3}));
  params.copies = 5;  // More copies than drawable elements: each once.
  EXPECT_EQ(DrawSymmetries(D4(), two, params, rng).size(), 2u);
}

TEST(ElementDrawTest, AForcedElementAugmentsAndMovesTheStreamAsOneDraw) {
  std::mt19937_64 rng(2), plain(2);
  const auto draws = DrawSymmetries(D4(), symmetry::Lambdas::Same(0, 0.7), DrawParams{}, rng, 5);
  ASSERT_EQ(draws.size(), 1u);
  EXPECT_EQ(draws[0].element, 4u);
  EXPECT_TRUE(draws[0].augment);
  DrawSymmetry(D4(), symmetry::Lambdas::Same(0, 0.7), DrawParams{}, plain);
  EXPECT_EQ(rng(), plain());
  EXPECT_THROW(DrawSymmetries(D4(), symmetry::Lambdas::Same(1, 1), DrawParams{}, rng, 8), Error);
}

}  // namespace
}  // namespace pse::learner
