#include "tools/variants.h"

#include "core/error.h"
#include "core/flags.h"

namespace pse::tools {

void ApplyVariant(std::string name, proto::ExperimentConfig* c) {
  if (name == "config") return;  // The config's own variant and symmetry settings, as without --variant.
  if (name == "mpn" || name == "eq-mpn" || name == "mpn-pse") {
    c->mutable_mappo()->set_network(name == "eq-mpn" ? proto::EQ_MPN : proto::MPN);
    name = name == "mpn-pse" ? "pse" : "baseline";
  }
  const bool in_place = name == "pse-in-place", d4 = name == "pse-d4" || in_place;
  if (in_place && c->algorithm() != proto::MAPPO) {
    throw Error("--variant pse-in-place replaces samples in MAPPO's update; QMIX and MADDPG join their copies (use pse)");
  }
  proto::Variant v = proto::PSE;
  if (!d4 && (!proto::Variant_Parse(EnumFlagName(name), &v) || v == proto::VARIANT_UNSPECIFIED)) {
    throw Error("unknown variant '" + name +
                "' (choose baseline, se, pse, pse-d4, pse-in-place, config, or for wildlife mpn, eq-mpn, mpn-pse)");
  }
  c->set_variant(v);
  c->mutable_symmetry()->set_group(d4 ? proto::SymmetryConfig::D4 : proto::SymmetryConfig::C4);
  c->mutable_symmetry()->set_per_element_lambda(d4);
  c->mutable_symmetry()->set_element_draw(d4 ? proto::SymmetryConfig::BY_LAMBDA : proto::SymmetryConfig::UNIFORM);
  c->mutable_symmetry()->set_copies(d4 && !in_place ? 0 : 1);
  c->mutable_symmetry()->set_augment(in_place ? proto::SymmetryConfig::IN_PLACE : proto::SymmetryConfig::JOIN);
  c->mutable_symmetry()->set_copy_anchor(proto::SymmetryConfig::SAMPLE);
  c->mutable_symmetry()->set_in_place_lr_scale(1.0);
  c->mutable_symmetry()->set_join_at_most(0);
}

}  // namespace pse::tools
