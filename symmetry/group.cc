#include "symmetry/group.h"

#include <numeric>
#include <sstream>
#include <utility>

#include "core/error.h"

namespace pse::symmetry {
namespace {

// Rotates (x, y) in place by q quarter turns: exact in floating point.
template <typename T>
void RotateInPlace(int q, T* x, T* y) {
  const T a = *x, b = *y;
  switch (q) {
    case 1: *x = -b; *y = a; break;
    case 2: *x = -a; *y = -b; break;
    case 3: *x = b; *y = -a; break;
    default: break;
  }
}

// The spatial part R^q·F^r on one (x, y) in place.
template <typename T>
void TransformInPlace(int q, bool reflected, T* x, T* y) {
  if (reflected) *y = -*y;
  RotateInPlace(q, x, y);
}

// An S×S image under R^q·F^r: pixel (r, c) moves as the vector from the
// centre pixel, in doubled coordinates (2r − S + 1, 2c − S + 1) so that even
// sides stay integral.
template <typename T>
void TransformImage(int q, bool reflected, int side, const T* in, T* out) {
  for (int r = 0; r < side; ++r) {
    for (int c = 0; c < side; ++c) {
      int u = 2 * r - side + 1, v = 2 * c - side + 1;
      TransformInPlace(q, reflected, &u, &v);
      out[((u + side - 1) / 2) * side + (v + side - 1) / 2] = in[r * side + c];
    }
  }
}

// Copies `slots` from `in` to `out` (same offsets), transforming 2-D slots and
// images and negating pseudo-scalars under a reflection.
template <typename T>
void TransformSlots(int q, bool reflected, const std::vector<Slot>& slots, int image_side, const T* in, T* out) {
  int k = 0;
  for (Slot s : slots) {
    switch (s) {
      case Slot::kSquareImage:
        TransformImage(q, reflected, image_side, in + k, out + k);
        k += image_side * image_side;
        break;
      case Slot::kScalar:
        out[k] = in[k];
        k += 1;
        break;
      case Slot::kPseudoScalar:
        out[k] = reflected ? -in[k] : in[k];
        k += 1;
        break;
      case Slot::kVec2:
        out[k] = in[k];
        out[k + 1] = in[k + 1];
        TransformInPlace(q, reflected, &out[k], &out[k + 1]);
        k += 2;
        break;
    }
  }
}

template <typename Vec>
Vec ApplyImpl(const GroupElement& g, const Layout& layout, const Eigen::Ref<const Vec>& v) {
  if (v.size() != layout.size()) {
    throw Error("symmetry: vector of size " + std::to_string(v.size()) + " does not match its layout of size " +
                std::to_string(layout.size()));
  }
  if (layout.agents != 0 && layout.agents != g.agents()) {
    throw Error("symmetry: layout has " + std::to_string(layout.agents) + " agents, group element " +
                std::to_string(g.agents()));
  }
  Vec out(v.size());
  const int block = layout.agent_block_size();
  for (int i = 0; i < layout.agents; ++i) {
    const int to = g.permutation()[static_cast<size_t>(i)];
    TransformSlots(g.quarter_turns(), g.reflected(), layout.agent_block, layout.image_side, v.data() + i * block, out.data() + to * block);
  }
  const int shared = layout.agents * block;
  TransformSlots(g.quarter_turns(), g.reflected(), layout.shared, layout.image_side, v.data() + shared, out.data() + shared);
  return out;
}

}  // namespace

GroupElement GroupElement::Identity(int agents) { return Rotation(0, agents); }

GroupElement GroupElement::Rotation(int quarter_turns, int agents) {
  std::vector<int> identity(static_cast<size_t>(agents));
  std::iota(identity.begin(), identity.end(), 0);
  return GroupElement(quarter_turns, std::move(identity));
}

GroupElement GroupElement::Reflection(int quarter_turns, int agents) {
  return GroupElement(quarter_turns, Rotation(0, agents).permutation(), true);
}

GroupElement::GroupElement(int quarter_turns, std::vector<int> permutation, bool reflected)
    : quarter_turns_(((quarter_turns % 4) + 4) % 4), permutation_(std::move(permutation)), reflected_(reflected) {
  std::vector<bool> seen(permutation_.size(), false);
  for (int p : permutation_) {
    if (p < 0 || p >= agents() || seen[static_cast<size_t>(p)]) {
      throw Error("symmetry: not a permutation of 0.." + std::to_string(agents() - 1));
    }
    seen[static_cast<size_t>(p)] = true;
  }
}

bool GroupElement::is_identity() const {
  if (quarter_turns_ != 0 || reflected_) return false;
  for (int i = 0; i < agents(); ++i) {
    if (permutation_[static_cast<size_t>(i)] != i) return false;
  }
  return true;
}

GroupElement GroupElement::Compose(const GroupElement& h) const {
  if (h.agents() != agents()) throw Error("symmetry: composing elements of different agent counts");
  std::vector<int> p(permutation_.size());
  for (size_t i = 0; i < p.size(); ++i) p[i] = permutation_[static_cast<size_t>(h.permutation_[i])];
  // R^a·F^r · R^b·F^s = R^{a ± b}·F^{r xor s}: F·R^b = R^{−b}·F.
  const int q = quarter_turns_ + (reflected_ ? -h.quarter_turns_ : h.quarter_turns_);
  return GroupElement(q, std::move(p), reflected_ != h.reflected_);
}

GroupElement GroupElement::Inverse() const {
  std::vector<int> p(permutation_.size());
  for (size_t i = 0; i < p.size(); ++i) p[static_cast<size_t>(permutation_[i])] = static_cast<int>(i);
  // (R^q·F)^{−1} = F·R^{−q} = R^q·F: a reflection is its own inverse.
  return GroupElement(reflected_ ? quarter_turns_ : 4 - quarter_turns_, std::move(p), reflected_);
}

Eigen::VectorXf GroupElement::Apply(const Layout& layout, const Eigen::Ref<const Eigen::VectorXf>& v) const {
  return ApplyImpl<Eigen::VectorXf>(*this, layout, v);
}

Eigen::VectorXd GroupElement::Apply(const Layout& layout, const Eigen::Ref<const Eigen::VectorXd>& v) const {
  return ApplyImpl<Eigen::VectorXd>(*this, layout, v);
}

Eigen::MatrixXf GroupElement::ApplyRows(const Layout& row_layout, const Eigen::Ref<const Eigen::MatrixXf>& rows) const {
  if (rows.rows() != agents() || rows.cols() != row_layout.size()) {
    throw Error("symmetry: observation matrix is " + std::to_string(rows.rows()) + "×" + std::to_string(rows.cols()) +
                ", expected " + std::to_string(agents()) + "×" + std::to_string(row_layout.size()));
  }
  Eigen::MatrixXf out(rows.rows(), rows.cols());
  for (int i = 0; i < agents(); ++i) {
    const Eigen::VectorXf row = rows.row(i).transpose();
    out.row(permutation_[static_cast<size_t>(i)]) = ApplyImpl<Eigen::VectorXf>(*this, row_layout, row).transpose();
  }
  return out;
}

int GroupElement::MapDiscreteAction(const ActionLayout& layout, int action) const {
  if (layout.num_actions == 0) return action;
  if (action < 0 || action >= layout.num_actions) throw Error("symmetry: discrete action out of range");
  if (reflected_) {
    if (layout.reflection_map.size() != static_cast<size_t>(layout.num_actions)) {
      throw Error("symmetry: this task's actions declare no reflection");
    }
    action = layout.reflection_map[static_cast<size_t>(action)];
  }
  if (layout.kind != ActionKind::kDiscreteDirections) return action;
  for (int k = 0; k < quarter_turns_; ++k) action = layout.quarter_turn_map[static_cast<size_t>(action)];
  return action;
}

Eigen::MatrixXf GroupElement::ApplyActions(const ActionLayout& layout, const Eigen::Ref<const Eigen::MatrixXf>& actions) const {
  if (actions.rows() != agents() || actions.cols() != layout.dim) {
    throw Error("symmetry: action matrix is " + std::to_string(actions.rows()) + "×" + std::to_string(actions.cols()) +
                ", expected " + std::to_string(agents()) + "×" + std::to_string(layout.dim));
  }
  Eigen::MatrixXf out(actions.rows(), actions.cols());
  for (int i = 0; i < agents(); ++i) {
    Eigen::VectorXf a = actions.row(i).transpose();
    switch (layout.kind) {
      case ActionKind::kDiscreteDirections:
        a(0) = static_cast<float>(MapDiscreteAction(layout, static_cast<int>(a(0))));
        break;
      case ActionKind::kVec2:
        TransformInPlace(quarter_turns_, reflected_, &a(0), &a(1));
        break;
      case ActionKind::kBodyFrame:
        if (layout.num_actions > 0) {
          a(0) = static_cast<float>(MapDiscreteAction(layout, static_cast<int>(a(0))));
        } else if (reflected_) {
          std::swap(a(0), a(1));  // The left wheel is now on the right.
        }
        break;
    }
    out.row(permutation_[static_cast<size_t>(i)]) = a.transpose();
  }
  return out;
}

Eigen::Vector2d GroupElement::Transform2(const Eigen::Vector2d& v) const {
  Eigen::Vector2d out = v;
  TransformInPlace(quarter_turns_, reflected_, &out(0), &out(1));
  return out;
}

GroupElement GroupElement::SpatialPart(int agents) const {
  return GroupElement(quarter_turns_, Rotation(0, agents).permutation(), reflected_);
}

std::string GroupElement::Label() const {
  const std::string rot = "rot" + std::to_string(90 * quarter_turns_);
  if (!reflected_) return rot;
  return quarter_turns_ == 0 ? "flip" : "flip_" + rot;
}

std::string GroupElement::ToString() const {
  std::ostringstream out;
  out << "rot" << 90 * quarter_turns_ << (reflected_ ? " flip" : "");
  bool identity_perm = true;
  for (int i = 0; i < agents(); ++i) identity_perm &= permutation_[static_cast<size_t>(i)] == i;
  if (!identity_perm) {
    out << " perm[";
    for (int i = 0; i < agents(); ++i) out << (i ? "," : "") << permutation_[static_cast<size_t>(i)];
    out << "]";
  }
  return out.str();
}

std::vector<GroupElement> NonIdentityElements(bool dihedral, int agents) {
  std::vector<GroupElement> out;
  for (int q = 1; q < 4; ++q) out.push_back(GroupElement::Rotation(q, agents));
  if (dihedral) {
    for (int q = 0; q < 4; ++q) out.push_back(GroupElement::Reflection(q, agents));
  }
  return out;
}

}  // namespace pse::symmetry
