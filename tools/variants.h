// The --variant names of pse train, pse bench and pse experiment, as config
// fields.
//
// baseline | se | pse (the paper's: C4, one λ from the mean D, one element
// per update) | pse-d4 (the dihedral group, λ per element, every element in C1
// joins each update: docs/learning_experiments.md §11) | pse-in-place (the
// dihedral group, λ per element, each sample replaced by a copy drawn by λ1:
// the baseline's rows per update, §13), whatever the
// config's symmetry settings. Wildlife's three methods (the paper's Fig. 6)
// also set the network: mpn (baseline MPN), eq-mpn (baseline EQ-MPN, the
// symmetry built in) and mpn-pse (pse on MPN). config: the config as it is
// (its own variant, as `pse train` without --variant), so that a grid can
// pair a config's shipped PSE with the others.
//
// Every name but `config` sets variant and symmetry.group, per_element_lambda,
// element_draw, copies, augment, copy_anchor, in_place_lr_scale and
// join_at_most, so a variant's symmetry settings do not depend on the config's
// (its network, d_threshold, β and the rest stay the config's).
#pragma once

#include <string>

#include "proto/config.pb.h"

namespace pse::tools {

// Throws pse::Error for an unknown name, or pse-in-place on an off-policy
// algorithm (QMIX and MADDPG join their copies).
void ApplyVariant(std::string name, proto::ExperimentConfig* config);

}  // namespace pse::tools
