#include "symmetry/layout.h"

namespace pse::symmetry {
namespace {

int SizeOf(const std::vector<Slot>& slots) {
  int n = 0;
  for (Slot s : slots) n += s == Slot::kVec2 ? 2 : 1;
  return n;
}

}  // namespace

int Layout::agent_block_size() const { return SizeOf(agent_block); }
int Layout::shared_size() const { return SizeOf(shared); }

std::vector<Slot> Repeat(Slot slot, int count) { return std::vector<Slot>(static_cast<size_t>(count), slot); }

std::vector<Slot> Concat(std::vector<std::vector<Slot>> parts) {
  std::vector<Slot> out;
  for (auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

}  // namespace pse::symmetry
