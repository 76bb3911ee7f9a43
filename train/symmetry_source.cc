#include "train/symmetry_source.h"

#include <cstdio>
#include <utility>

#include "rollout/symmetry_estimator.h"

namespace pse::train {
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
  rollout::QuantifyOptions o = rollout::QuantifyOptionsFromConfig(config);
  o.samples = samples;
  o.mmd_draws = 0;
  const rollout::QuantifyResult r = rollout::Quantify(o);
  std::vector<double> per_element;
  for (const symmetry::MeanStd& m : r.per_element) per_element.push_back(m.mean);
  class Estimated : public Fixed {
   public:
    Estimated(double d, std::vector<double> per_element, int n) : Fixed(d), per_element_(std::move(per_element)), n_(n) {}
    std::vector<double> DPerElement() override { return per_element_; }
    std::string Describe() const override {
      return "D estimated in process from " + std::to_string(n_) + " paired rollouts";
    }

   private:
    std::vector<double> per_element_;
    int n_;
  };
  return std::make_unique<Estimated>(r.d.mean, std::move(per_element), samples);
}

}  // namespace pse::train
