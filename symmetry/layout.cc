#include "symmetry/layout.h"

namespace pse::symmetry {

int Layout::slot_size(Slot slot) const {
  switch (slot) {
    case Slot::kVec2: return 2;
    case Slot::kSquareImage: return image_side * image_side;
    default: return 1;
  }
}

std::string Layout::Signature() const {
  auto letters = [](const std::vector<Slot>& slots) {
    std::string out;
    for (Slot s : slots) out += s == Slot::kVec2 ? 'v' : s == Slot::kScalar ? 's' : s == Slot::kPseudoScalar ? 'p' : 'i';
    return out;
  };
  return std::to_string(agents) + "x[" + letters(agent_block) + "]+" + letters(shared);
}

int Layout::agent_block_size() const { return size_of(agent_block); }
int Layout::shared_size() const { return size_of(shared); }

int Layout::size_of(const std::vector<Slot>& slots) const {
  int n = 0;
  for (Slot s : slots) n += slot_size(s);
  return n;
}

std::vector<Slot> Repeat(Slot slot, int count) { return std::vector<Slot>(static_cast<size_t>(count), slot); }

std::vector<Slot> Concat(std::vector<std::vector<Slot>> parts) {
  std::vector<Slot> out;
  for (auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

}  // namespace pse::symmetry
