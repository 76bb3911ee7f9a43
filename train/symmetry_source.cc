#include "train/symmetry_source.h"

#include <algorithm>
#include <cstdio>
#include <utility>

#include "core/error.h"
#include "quantifier/symmetry_window.h"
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

std::unique_ptr<SymmetrySource> OnlineSymmetry(const proto::ExperimentConfig& config) {
  class Online : public SymmetrySource {
   public:
    explicit Online(const proto::ExperimentConfig& config)
        : window_(config, /*measure_delta=*/false),
          per_iteration_(static_cast<int>(config.symmetry().train_samples_per_iteration())),
          horizon_(static_cast<int>(config.symmetry().horizon())),
          fallback_(config.symmetry().fallback_d()) {}
    double D() override { return window_.ready() ? window_.D() : fallback_; }
    std::vector<double> DPerElement() override { return window_.ready() ? window_.DPerElement() : std::vector<double>{}; }
    std::string Describe() const override {
      return "D followed online: " + std::to_string(per_iteration_) + " states per iteration (one per env, at a drawn step) into a window of " +
             std::to_string(window_.window_size()) + "; fallback D until it holds " + std::to_string(window_.min_samples()) + " samples";
    }
    bool wants_rollouts() const override { return true; }
    void Observe(const rollout::RolloutBatch& batch) override {
      if (batch.steps < horizon_) {
        if (!warned_short_) std::printf("[train] warning: rollouts of %d steps are shorter than symmetry.horizon %d: "
                                        "D stays at fallback_d\n", batch.steps, horizon_);
        warned_short_ = true;
        return;
      }
      const int n = std::min(per_iteration_, batch.envs);  // Each state once.
      for (int j = 0; j < n; ++j) {
        try {
          window_.Measure(quantifier::SampleOfBatch(batch, static_cast<int>(next_env_++ % batch.envs), horizon_));
        } catch (const std::exception& e) {  // As the service: counted, warned once, training goes on.
          if (failed_++ == 0) std::printf("[train] warning: cannot measure D on a recorded state: %s\n", e.what());
        }
      }
    }
    void Save(proto::Checkpoint* c) const override {
      c->mutable_rollout()->set_symmetry_window(std::to_string(next_env_) + "\n" + window_.SaveState());
    }
    bool Restore(const proto::Checkpoint& c) override {
      if (!c.rollout().has_symmetry_window()) return false;
      const std::string& text = c.rollout().symmetry_window();
      const size_t line = text.find('\n');
      const std::string next = text.substr(0, line == std::string::npos ? 0 : line);
      if (next.empty() || next.find_first_not_of("0123456789") != std::string::npos) {
        throw Error("checkpoint: a malformed symmetry window");
      }
      next_env_ = std::stoull(next);
      window_.RestoreState(text.substr(line + 1));
      return true;
    }

   private:
    quantifier::SymmetryWindow window_;
    int per_iteration_, horizon_;
    double fallback_;
    uint64_t next_env_ = 0;
    uint64_t failed_ = 0;
    bool warned_short_ = false;
  };
  return std::make_unique<Online>(config);
}

std::unique_ptr<SymmetrySource> SymmetryFor(const proto::ExperimentConfig& config, std::optional<double> fixed_d,
                                            int estimate_samples) {
  if (fixed_d) return FixedSymmetry(*fixed_d);
  if (config.variant() != proto::PSE) return FixedSymmetry(config.symmetry().fallback_d());
  if (config.algorithm() == proto::MAPPO && config.symmetry().train_samples_per_iteration() > 0) {
    return OnlineSymmetry(config);
  }
  return EstimatedSymmetry(config, estimate_samples);
}

}  // namespace pse::train
