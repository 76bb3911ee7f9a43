// The training state a checkpoint carries beside the weights — optimisers and
// target networks — as one LibTorch archive of named parts, so a learner lists
// its parts once for saving and loading. Includes LibTorch.
#pragma once

#include <torch/torch.h>

#include <string>
#include <utility>
#include <vector>

namespace pse::learner {

struct ArchivePart {
  std::string name;
  torch::nn::Module* module = nullptr;        // One of the two.
  torch::optim::Optimizer* optimizer = nullptr;
};

// Serialised bytes of every part.
std::string SaveTrainState(const std::vector<ArchivePart>& parts);

// Loads every part from `bytes`; throws pse::Error naming `what` if a part is
// missing or does not fit.
void LoadTrainState(const std::string& bytes, const std::vector<ArchivePart>& parts, const std::string& what);

}  // namespace pse::learner
