// Data-parallel learners (several learner processes, one set of weights):
// ranks 0…M−1 join one c10d Gloo process group through a TCPStore that rank 0
// serves, each computes gradients on its own share of the data, and
// SumGradients adds them across ranks before every optimiser step, so every
// rank takes the same step and holds the same parameters. A group of one
// (Single) makes every call return its input unchanged. Includes LibTorch.
// Not thread-safe: one group per learner, used from one thread.
#pragma once

#include <torch/torch.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "proto/config.pb.h"

namespace pse::learner {

// A collective that failed: a rank died or stalled past the timeout. The
// group cannot go on; its members exit and re-form (pse up, Kubernetes).
class GroupError : public Error {
 public:
  using Error::Error;
};

struct LearnerGroupOptions {
  int rank = 0;
  int size = 1;
  std::string host = "127.0.0.1";  // Rank 0's address; it serves the rendezvous store.
  int port = 29400;                // The store's TCP port.
  std::chrono::milliseconds timeout{30000};  // Joining, and every collective.
  // The address this rank's Gloo transport binds: empty = 127.0.0.1 when
  // `host` is a loopback address (pse up, tests), else this machine's host
  // name (a pod's own address in Kubernetes).
  std::string device_host;
};

// The rendezvous and timeout a run's config sets (services.learner_*); the
// caller gives the rank and the group's size.
LearnerGroupOptions LearnerGroupOptionsFromConfig(const proto::ExperimentConfig& config);

class LearnerGroup {
 public:
  // Joins the group, waiting (up to options.timeout) for every rank. Throws
  // pse::Error naming the address and the cause when the group cannot form.
  static std::unique_ptr<LearnerGroup> Join(const LearnerGroupOptions& options);
  // The group of one learner.
  static std::unique_ptr<LearnerGroup> Single();

  virtual ~LearnerGroup() = default;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }

  // Count, mean and mean of squares of values spread over the ranks.
  struct Moments {
    double count = 0, mean = 0, mean_sq = 0;
  };
  Moments GlobalMoments(const double* values, int64_t n);

  // `values` ← their sum over ranks (float32, float64 or int64, any shape).
  virtual void Sum(torch::Tensor& values) = 0;
  // `values` ← rank `root`'s (same shape and dtype on every rank).
  virtual void Broadcast(torch::Tensor& values, int root) = 0;
  // Rank 0's `bytes` on every rank (what the others pass is ignored).
  std::string BroadcastBytes(const std::string& bytes);
  // True on every rank if `mine` is true on every rank.
  bool AllAgree(bool mine);
  // Every parameter's gradient ← its sum over ranks, in one flat all-reduce
  // (the parameters share one dtype); a parameter without a gradient counts
  // as zeros and gets one.
  void SumGradients(const std::vector<torch::Tensor>& parameters);

  // Time spent in collectives and the bytes they reduced, since the start.
  double collective_seconds() const { return collective_seconds_; }
  uint64_t collective_bytes() const { return collective_bytes_; }

 protected:
  LearnerGroup(int rank, int size) : rank_(rank), size_(size) {}
  double collective_seconds_ = 0;
  uint64_t collective_bytes_ = 0;

 private:
  int rank_, size_;
};

// The share of `rows` (consecutive blocks, as even as possible) that `rank` of
// `size` takes: [begin, end).
std::pair<int64_t, int64_t> RankShare(int64_t rows, int rank, int size);

}  // namespace pse::learner
