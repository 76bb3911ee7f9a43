#include "learner/symmetry_source.h"

#include <cstdio>

#include "quantifier/estimator.h"

namespace pse::learner {
namespace {

class Fixed : public SymmetrySource {
 public:
  explicit Fixed(double d) : d_(d) {}
  double D() override { return d_; }
  std::string Describe() const override { return "fixed D = " + std::to_string(d_); }

 private:
  double d_;
};

}  // namespace

std::unique_ptr<SymmetrySource> FixedSymmetry(double d) { return std::make_unique<Fixed>(d); }

std::unique_ptr<SymmetrySource> EstimatedSymmetry(const proto::ExperimentConfig& config, int samples) {
  quantifier::QuantifyOptions o = quantifier::QuantifyOptionsFromConfig(config);
  o.samples = samples;
  o.mmd_draws = 0;
  const double d = quantifier::Quantify(o).d.mean;
  class Estimated : public Fixed {
   public:
    Estimated(double d, int n) : Fixed(d), n_(n) {}
    std::string Describe() const override {
      return "D estimated in process from " + std::to_string(n_) + " paired rollouts";
    }

   private:
    int n_;
  };
  return std::make_unique<Estimated>(d, samples);
}

}  // namespace pse::learner
