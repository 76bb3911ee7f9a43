#include "learner/learner_group.h"

// ProcessGroupGloo.hpp declares its class only under this switch, which
// Debian's LibTorch was built with (the symbols are in libtorch_cpu).
#ifndef USE_C10D_GLOO
#define USE_C10D_GLOO 1
#endif
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <unistd.h>

#include <cstring>
#include <string>

#include "core/error.h"

namespace pse::learner {
namespace {

class SingleLearner final : public LearnerGroup {
 public:
  SingleLearner() : LearnerGroup(0, 1) {}
  void Sum(torch::Tensor&) override {}
  void Broadcast(torch::Tensor&, int) override {}
};

class GlooGroup final : public LearnerGroup {
 public:
  GlooGroup(const LearnerGroupOptions& o, c10::intrusive_ptr<c10d::ProcessGroupGloo> group)
      : LearnerGroup(o.rank, o.size), group_(std::move(group)) {}

  void Sum(torch::Tensor& values) override {
    Collective("all-reduce", values, [&](std::vector<at::Tensor>& t) { return group_->allreduce(t); });
  }
  void Broadcast(torch::Tensor& values, int root) override {
    c10d::BroadcastOptions options;
    options.rootRank = root;
    Collective("broadcast", values, [&](std::vector<at::Tensor>& t) { return group_->broadcast(t, options); });
  }

 private:
  template <typename Run>
  void Collective(const char* what, torch::Tensor& values, Run run) {
    const auto start = std::chrono::steady_clock::now();
    std::vector<at::Tensor> tensors{values.is_contiguous() ? values : values.contiguous()};
    try {
      run(tensors)->wait();
    } catch (const std::exception& e) {
      // A rank that died or stalled: the group cannot go on, and its members restart together.
      throw GroupError(std::string("learner group: ") + what + " failed (a rank left or timed out): " + e.what());
    }
    if (!values.is_contiguous()) values.copy_(tensors[0]);
    collective_bytes_ += static_cast<uint64_t>(values.numel() * values.element_size());
    collective_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  c10::intrusive_ptr<c10d::ProcessGroupGloo> group_;
};

std::string DeviceHost(const LearnerGroupOptions& o) {
  if (!o.device_host.empty()) return o.device_host;
  if (o.host == "localhost" || o.host.rfind("127.", 0) == 0) return "127.0.0.1";
  char name[256] = {};
  ::gethostname(name, sizeof(name) - 1);
  return name;
}

}  // namespace

std::unique_ptr<LearnerGroup> LearnerGroup::Single() { return std::make_unique<SingleLearner>(); }

LearnerGroupOptions LearnerGroupOptionsFromConfig(const proto::ExperimentConfig& config) {
  LearnerGroupOptions o;
  o.host = config.services().learner_rendezvous_host();
  o.port = static_cast<int>(config.services().learner_rendezvous_port());
  o.timeout = std::chrono::milliseconds(static_cast<int64_t>(1000 * config.services().learner_group_timeout_s()));
  return o;
}

std::unique_ptr<LearnerGroup> LearnerGroup::Join(const LearnerGroupOptions& o) {
  if (o.size < 1 || o.rank < 0 || o.rank >= o.size) {
    throw Error("learner group: rank " + std::to_string(o.rank) + " is not in a group of " + std::to_string(o.size));
  }
  if (o.size == 1) return Single();
  if (o.port <= 0 || o.port > 65535) throw Error("learner group: bad rendezvous port " + std::to_string(o.port));
  const std::string where = o.host + ":" + std::to_string(o.port);
  try {
    c10d::TCPStoreOptions store_options;
    store_options.port = static_cast<std::uint16_t>(o.port);
    store_options.isServer = o.rank == 0;
    store_options.numWorkers = static_cast<std::size_t>(o.size);
    store_options.waitWorkers = true;
    store_options.timeout = o.timeout;
    auto store = c10::make_intrusive<c10d::TCPStore>(o.host, store_options);
    auto options = c10d::ProcessGroupGloo::Options::create(o.timeout);
    options->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname(DeviceHost(o)));
    auto group = c10::make_intrusive<c10d::ProcessGroupGloo>(store, o.rank, o.size, options);
    return std::make_unique<GlooGroup>(o, std::move(group));
  } catch (const std::exception& e) {
    throw Error("learner group: rank " + std::to_string(o.rank) + " of " + std::to_string(o.size) +
                " could not join at " + where + ": " + e.what());
  }
}

void LearnerGroup::SumGradients(const std::vector<torch::Tensor>& parameters) {
  if (!distributed() || parameters.empty()) return;
  std::vector<torch::Tensor> grads;
  grads.reserve(parameters.size());
  for (const torch::Tensor& p : parameters) {
    torch::Tensor& g = p.mutable_grad();
    if (!g.defined()) g = torch::zeros_like(p);
    grads.push_back(g);
  }
  // One flat buffer: a collective per parameter would pay its latency ~10× per step.
  torch::Tensor flat = torch::cat([&] {
    std::vector<torch::Tensor> views;
    for (const torch::Tensor& g : grads) views.push_back(g.reshape({-1}));
    return views;
  }());
  Sum(flat);
  int64_t offset = 0;
  for (torch::Tensor& g : grads) {
    g.copy_(flat.narrow(0, offset, g.numel()).view_as(g));
    offset += g.numel();
  }
}

std::string LearnerGroup::BroadcastBytes(const std::string& bytes) {
  if (!distributed()) return bytes;
  torch::Tensor size = torch::tensor({static_cast<int64_t>(rank() == 0 ? bytes.size() : 0)});
  Broadcast(size, 0);
  torch::Tensor data = torch::zeros({size.item<int64_t>()}, torch::kUInt8);
  if (rank() == 0 && !bytes.empty()) std::memcpy(data.data_ptr(), bytes.data(), bytes.size());
  Broadcast(data, 0);
  return std::string(static_cast<const char*>(data.data_ptr()), static_cast<size_t>(data.numel()));
}

bool LearnerGroup::AllAgree(bool mine) {
  if (!distributed()) return mine;
  torch::Tensor votes = torch::tensor({static_cast<int64_t>(mine ? 1 : 0)});
  Sum(votes);
  return votes.item<int64_t>() == size();
}

LearnerGroup::Moments LearnerGroup::GlobalMoments(const double* values, int64_t n) {
  double sums[3] = {static_cast<double>(n), 0, 0};
  for (int64_t i = 0; i < n; ++i) {
    sums[1] += values[i];
    sums[2] += values[i] * values[i];
  }
  torch::Tensor t = torch::from_blob(sums, {3}, torch::kFloat64);
  Sum(t);
  Moments m;
  m.count = sums[0];
  if (m.count > 0) {
    m.mean = sums[1] / m.count;
    m.mean_sq = sums[2] / m.count;
  }
  return m;
}

std::pair<int64_t, int64_t> RankShare(int64_t rows, int rank, int size) {
  return {rows * rank / size, rows * (rank + 1) / size};
}

}  // namespace pse::learner
