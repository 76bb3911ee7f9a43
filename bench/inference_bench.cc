#include "bench/inference_bench.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>

#include "nn/eigen_policy.h"
#include "nn/model_spec.h"
#include "nn/networks.h"

namespace pse::bench {
namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

std::string InferenceResult::Json() const {
  std::ostringstream out;
  out.precision(5);
  out << "{\"bench\": \"inference\"";
  for (const auto& r : rows) {
    out << ", \"eigen_us_b" << r.batch << "\": " << r.eigen_us << ", \"torch_us_b" << r.batch << "\": " << r.torch_us;
  }
  const auto find = [this](int b) {
    for (const auto& r : rows) if (r.batch == b) return r;
    return InferenceRow{};
  };
  const InferenceRow b1 = find(1), b32 = find(32);
  out << ", \"eigen_us\": " << b1.eigen_us << ", \"torch_us\": " << b1.torch_us
      << ", \"ratio_b1\": " << (b1.eigen_us > 0 ? b1.torch_us / b1.eigen_us : 0)
      << ", \"ratio_b32\": " << (b32.eigen_us > 0 ? b32.torch_us / b32.eigen_us : 0)
      << ", \"max_abs_diff\": " << max_abs_diff << "}";
  return out.str();
}

InferenceResult RunInferenceBench(int calls) {
  torch::set_num_threads(1);
  torch::manual_seed(3);
  // The formation-change actor: 8 observation values, 2 Gaussian means, 64-64 hidden.
  const proto::ModelSpec spec = nn::MlpSpec(8, 72, 2, /*discrete=*/false, {64, 64}, /*feature_norm=*/true);
  nn::Actor actor(spec);
  nn::Critic critic(spec);
  const nn::EigenPolicy eigen = nn::EigenPolicy::FromSnapshot(nn::ToSnapshot(actor, critic, spec));
  InferenceResult result;
  for (int batch : {1, 8, 32}) {
    const Eigen::MatrixXf obs = Eigen::MatrixXf::Random(batch, 8);
    // Torch gets the same values, row-major.
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = obs;
    const torch::Tensor in = torch::from_blob(rows.data(), {batch, 8}).clone();
    double eigen_best = 1e30, torch_best = 1e30;
    float sink = 0;
    for (int round = 0; round < 3; ++round) {  // Interleaved; the best round of each counts.
      auto start = Clock::now();
      for (int c = 0; c < calls; ++c) sink += eigen.Forward(obs)(0, 0);
      eigen_best = std::min(eigen_best, std::chrono::duration<double, std::micro>(Clock::now() - start).count() / calls);
      torch::InferenceMode guard;
      start = Clock::now();
      for (int c = 0; c < calls; ++c) sink += actor(in).data_ptr<float>()[0];
      torch_best = std::min(torch_best, std::chrono::duration<double, std::micro>(Clock::now() - start).count() / calls);
    }
    {
      torch::InferenceMode guard;
      const torch::Tensor t = actor(in).contiguous();
      const Eigen::MatrixXf e = eigen.Forward(obs);
      for (int r = 0; r < batch; ++r)
        for (int c = 0; c < 2; ++c) {
          result.max_abs_diff = std::max<double>(result.max_abs_diff, std::abs(e(r, c) - t[r][c].item<float>()));
        }
    }
    result.rows.push_back({batch, eigen_best, torch_best});
    std::printf("  batch %2d: Eigen %8.2f us, LibTorch %8.2f us per call, LibTorch/Eigen %.2f  (checksum %.3g)\n", batch,
                eigen_best, torch_best, torch_best / eigen_best, double(sink));
    std::fflush(stdout);
  }
  return result;
}

}  // namespace pse::bench
