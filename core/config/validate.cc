#include "core/config/validate.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "core/config/config.h"

namespace pse::config {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::Message;
using google::protobuf::Reflection;
using google::protobuf::TextFormat;

constexpr double kInf = std::numeric_limits<double>::infinity();

// An interval with open or closed ends.
struct Range {
  double lo;
  double hi;
  bool lo_open;
  bool hi_open;

  bool Contains(double v) const {
    if (std::isnan(v)) return false;
    if (lo_open ? v <= lo : v < lo) return false;
    if (hi_open ? v >= hi : v > hi) return false;
    return true;
  }
  std::string Describe() const {
    std::ostringstream out;
    if (hi == kInf) {
      out << "must be " << (lo_open ? "> " : ">= ") << lo;
    } else {
      out << "must be in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    }
    return out.str();
  }
};

constexpr Range Positive() { return {0, kInf, true, false}; }
constexpr Range NonNegative() { return {0, kInf, false, false}; }
constexpr Range AtLeastOne() { return {1, kInf, false, false}; }
constexpr Range UnitInterval() { return {0, 1, false, false}; }
constexpr Range Port() { return {0, 65535, false, false}; }

struct Rule {
  const char* path;  // Dotted field path from ExperimentConfig.
  Range range;
};

// Every numeric field with a constraint. Fields not listed accept any value
// of their type.
const Rule kRules[] = {
    {"level", NonNegative()},
    {"total_env_steps", AtLeastOne()},
    {"env.num_envs", AtLeastOne()},
    {"env.wind_strength", NonNegative()},
    {"env.wind_scale", Positive()},
    {"env.noise_bias", NonNegative()},
    {"env.formation_change.robot_penalty", NonNegative()},
    {"env.formation_change.success_bonus", NonNegative()},
    {"env.formation_change.robot_penalty_gap", NonNegative()},
    {"env.formation_change.contact_penalty", NonNegative()},
    {"env.formation_change.arena_scale", {0.5, 4, false, false}},
    {"env.formation_change.observed_robots", {1, 7, false, false}},  // Of the 8 robots, the others.
    {"eval.episodes", AtLeastOne()},
    {"symmetry.beta_augment", NonNegative()},
    {"symmetry.beta_loss", NonNegative()},
    {"symmetry.d_threshold", UnitInterval()},
    {"symmetry.fallback_d", UnitInterval()},
    {"symmetry.se_coefficient", UnitInterval()},
    {"symmetry.horizon", AtLeastOne()},
    {"symmetry.window", AtLeastOne()},
    {"symmetry.publish_period_s", Positive()},
    {"symmetry.in_place_lr_scale", Positive()},
    {"mappo.actor_lr", Positive()},
    {"mappo.critic_lr", Positive()},
    {"mappo.adam_eps", Positive()},
    {"mappo.gamma", UnitInterval()},
    {"mappo.gae_lambda", UnitInterval()},
    {"mappo.clip_param", Positive()},
    {"mappo.value_clip_param", Positive()},
    {"mappo.huber_delta", Positive()},
    {"mappo.entropy_coef", NonNegative()},
    {"mappo.value_loss_coef", NonNegative()},
    {"mappo.max_grad_norm", Positive()},
    {"mappo.ppo_epochs", AtLeastOne()},
    {"mappo.num_minibatches", AtLeastOne()},
    {"mappo.chunk_length", AtLeastOne()},
    {"mappo.rollout_steps", AtLeastOne()},
    {"mappo.hidden_sizes", AtLeastOne()},
    {"mappo.warm_start.epochs", AtLeastOne()},
    {"mappo.warm_start.learner_drives", UnitInterval()},
    {"mappo.action_std", NonNegative()},
    {"mappo.warm_start.lr", NonNegative()},
    {"mappo.warm_start.terrains", AtLeastOne()},
    {"off_policy.lr", Positive()},
    {"off_policy.gamma", UnitInterval()},
    {"off_policy.max_grad_norm", Positive()},
    {"off_policy.epsilon_start", UnitInterval()},
    {"off_policy.epsilon_end", UnitInterval()},
    {"off_policy.buffer_episodes", AtLeastOne()},
    {"off_policy.batch_episodes", AtLeastOne()},
    {"off_policy.samples_per_insert", Positive()},
    {"off_policy.target_update_tau", {0, 1, true, false}},
    {"off_policy.target_update_interval", AtLeastOne()},
    {"off_policy.hidden_sizes", AtLeastOne()},
    {"off_policy.mixing_embed", AtLeastOne()},
    {"off_policy.hypernet_hidden", AtLeastOne()},
    {"off_policy.exploration_noise", NonNegative()},
    {"off_policy.publish_every", AtLeastOne()},
    {"services.actors", AtLeastOne()},
    {"services.learner_threads", AtLeastOne()},
    {"services.learners", AtLeastOne()},
    {"services.learner_rendezvous_port", {1, 65535, false, false}},
    {"services.learner_group_timeout_s", Positive()},
    {"services.replay_metrics_port", Port()},
    {"services.learner_metrics_port", Port()},
    {"services.quantifier_metrics_port", Port()},
    {"services.actor_metrics_port", Port()},
    {"services.checkpoint_every", AtLeastOne()},
    {"bus.dds_domain", {0, 230, false, false}},
    {"bus.stream_max_samples", AtLeastOne()},
    {"services.replay_max_bytes", AtLeastOne()},
    {"services.keep_checkpoints", AtLeastOne()},
    {"services.prefetch_batches", {0, 8, false, false}},
    {"services.actor_lanes", {1, 2, false, false}},
    {"mappo.max_behaviour_weight", NonNegative()},  // More only ages data past the lag window.
    {"services.actor_credit_timeout_s", Positive()},
    {"services.replay_checkpoint_every", NonNegative()},
    {"bus.max_blocking_ms", AtLeastOne()},
};

double NumberAt(const Message& msg, const FieldDescriptor* field, int index) {
  const Reflection* r = msg.GetReflection();
  const bool rep = field->is_repeated();
  switch (field->cpp_type()) {
    case FieldDescriptor::CPPTYPE_DOUBLE:
      return rep ? r->GetRepeatedDouble(msg, field, index) : r->GetDouble(msg, field);
    case FieldDescriptor::CPPTYPE_FLOAT:
      return rep ? r->GetRepeatedFloat(msg, field, index) : r->GetFloat(msg, field);
    case FieldDescriptor::CPPTYPE_INT32:
      return rep ? r->GetRepeatedInt32(msg, field, index) : r->GetInt32(msg, field);
    case FieldDescriptor::CPPTYPE_INT64:
      return static_cast<double>(rep ? r->GetRepeatedInt64(msg, field, index)
                                     : r->GetInt64(msg, field));
    case FieldDescriptor::CPPTYPE_UINT32:
      return rep ? r->GetRepeatedUInt32(msg, field, index) : r->GetUInt32(msg, field);
    case FieldDescriptor::CPPTYPE_UINT64:
      return static_cast<double>(rep ? r->GetRepeatedUInt64(msg, field, index)
                                     : r->GetUInt64(msg, field));
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

// A field as written in the file: the message holding it, where it was written.
struct Located {
  const Message* parent = nullptr;
  const FieldDescriptor* field = nullptr;
  const TextFormat::ParseInfoTree* tree = nullptr;  // Of `parent`; may be null.
};

// Resolves a dotted path; returns false when any part was not set in the file.
bool Resolve(const Message& root, const TextFormat::ParseInfoTree& root_tree,
             const std::string& path, Located* out) {
  const Message* msg = &root;
  const TextFormat::ParseInfoTree* tree = &root_tree;
  std::istringstream parts(path);
  std::string part;
  std::vector<std::string> names;
  while (std::getline(parts, part, '.')) names.push_back(part);
  for (size_t i = 0; i < names.size(); ++i) {
    const FieldDescriptor* field = msg->GetDescriptor()->FindFieldByName(names[i]);
    if (field == nullptr) return false;  // A typo in kRules; caught by the config test.
    const Reflection* r = msg->GetReflection();
    const bool present = field->is_repeated() ? r->FieldSize(*msg, field) > 0 : r->HasField(*msg, field);
    if (!present) return false;
    if (i + 1 == names.size()) {
      *out = Located{msg, field, tree};
      return true;
    }
    tree = tree ? tree->GetTreeForNested(field, -1) : nullptr;
    msg = &r->GetMessage(*msg, field);
  }
  return false;
}

int LineOf(const Located& at, int index) {
  if (at.tree == nullptr) return 0;
  const auto loc = at.tree->GetLocation(at.field, at.field->is_repeated() ? index : -1);
  return loc.line < 0 ? 0 : loc.line + 1;
}

std::string FormatNumber(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

void CheckRule(const proto::ExperimentConfig& config, const TextFormat::ParseInfoTree& tree,
               const std::string& filename, const Rule& rule) {
  Located at;
  if (!Resolve(config, tree, rule.path, &at)) return;
  const int count = at.field->is_repeated() ? at.parent->GetReflection()->FieldSize(*at.parent, at.field) : 1;
  for (int i = 0; i < count; ++i) {
    const double value = NumberAt(*at.parent, at.field, i);
    if (!rule.range.Contains(value)) {
      throw ConfigError(filename, LineOf(at, i), rule.path,
                        rule.range.Describe() + ", got " + FormatNumber(value));
    }
  }
}

void Fail(const proto::ExperimentConfig& config, const TextFormat::ParseInfoTree& tree,
          const std::string& filename, const std::string& path, const std::string& what) {
  Located at;
  const int line = Resolve(config, tree, path, &at) ? LineOf(at, 0) : 0;
  throw ConfigError(filename, line, path, what);
}

bool ValidRunId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

}  // namespace

void ValidateConfig(const proto::ExperimentConfig& config, const TextFormat::ParseInfoTree& tree,
                    const std::string& filename) {
  if (!ValidRunId(config.run_id())) {
    Fail(config, tree, filename, "run_id",
         "must be 1-64 letters, digits, '_' or '-', got '" + config.run_id() + "'");
  }
  if (config.task() == proto::TASK_UNSPECIFIED) Fail(config, tree, filename, "task", "must name a task");
  if (config.algorithm() == proto::ALGORITHM_UNSPECIFIED) {
    Fail(config, tree, filename, "algorithm", "must name an algorithm");
  }
  if (config.variant() == proto::VARIANT_UNSPECIFIED) {
    Fail(config, tree, filename, "variant", "must be BASELINE, SE or PSE");
  }
  for (const Rule& rule : kRules) CheckRule(config, tree, filename, rule);
  if (config.off_policy().epsilon_end() > config.off_policy().epsilon_start()) {
    Fail(config, tree, filename, "off_policy.epsilon_end",
         "must not exceed off_policy.epsilon_start (" +
             FormatNumber(config.off_policy().epsilon_start()) + ")");
  }
  if (config.off_policy().batch_episodes() > config.off_policy().buffer_episodes()) {
    Fail(config, tree, filename, "off_policy.batch_episodes",
         "must not exceed off_policy.buffer_episodes (" +
             std::to_string(config.off_policy().buffer_episodes()) + ")");
  }
  if (const std::string why = LearnerGroupRefusal(config, config.services().learners()); !why.empty()) {
    Fail(config, tree, filename, "services.learners", why);
  }
  if (config.mappo().warm_start().iterations() > 0 && config.algorithm() != proto::MAPPO) {
    Fail(config, tree, filename, "mappo.warm_start.iterations",
         "is MAPPO's: QMIX and MADDPG start from their random episodes (off_policy.random_episodes)");
  }
  if (config.symmetry().augment() == proto::SymmetryConfig::IN_PLACE && config.algorithm() != proto::MAPPO) {
    Fail(config, tree, filename, "symmetry.augment",
         "IN_PLACE is MAPPO's: QMIX and MADDPG join each drawn copy to their sampled batch (JOIN)");
  }
  if (config.services().actor_lanes() > 1 && config.algorithm() != proto::MAPPO) {
    Fail(config, tree, filename, "services.actor_lanes",
         "is MAPPO's: QMIX's and MADDPG's actors step whole episodes on one lane");
  }
  if (config.symmetry().copy_anchor() == proto::SymmetryConfig::COPY && config.algorithm() != proto::MAPPO) {
    Fail(config, tree, filename, "symmetry.copy_anchor", "COPY anchors PPO's ratio: MAPPO's only");
  }
  if (config.symmetry().in_place_lr_scale() != 1.0 && config.symmetry().augment() != proto::SymmetryConfig::IN_PLACE) {
    Fail(config, tree, filename, "symmetry.in_place_lr_scale",
         "scales an in-place update's learning rates with λ1: set symmetry.augment IN_PLACE");
  }
  if (config.symmetry().min_samples() > config.symmetry().window()) {
    Fail(config, tree, filename, "symmetry.min_samples",
         "must not exceed symmetry.window (" + std::to_string(config.symmetry().window()) +
             "): the window would never hold that many samples, and D would stay at fallback_d");
  }
  if (config.symmetry().join_at_most() > 0 && config.symmetry().augment() != proto::SymmetryConfig::IN_PLACE) {
    Fail(config, tree, filename, "symmetry.join_at_most",
         "switches an in-place update to joined copies when few elements are in C1: set symmetry.augment IN_PLACE");
  }
  if (config.task() == proto::WILDLIFE && config.env().wind_strength() > 0) {
    Fail(config, tree, filename, "env.wind_strength",
         "has no effect on wildlife, a grid world: its symmetry breaking is the level's +x slip");
  }
  if (config.task() == proto::WILDLIFE && (config.env().grid_size() < 3 || config.env().grid_size() % 2 == 0)) {
    Fail(config, tree, filename, "env.grid_size",
         "must be odd and ≥ 3 (rotations about the centre cell map the grid onto itself), got " +
             std::to_string(config.env().grid_size()));
  }
  if (config.services().has_checkpoint_dir() && config.services().checkpoint_dir().empty()) {
    Fail(config, tree, filename, "services.checkpoint_dir", "must not be empty");
  }
  if (config.bus().has_security()) {
    const proto::BusSecurityConfig& s = config.bus().security();
    const bool all_files = !s.identity_ca().empty() && !s.permissions_ca().empty() && !s.governance().empty() &&
                           !s.identity_certificate().empty() && !s.private_key().empty() && !s.permissions().empty();
    if (s.directory().empty() && !all_files) {
      Fail(config, tree, filename, "bus.security",
           "needs a directory (from pse security init) or all six files (identity_ca, permissions_ca, governance, "
           "identity_certificate, private_key, permissions)");
    }
  }
}

bool AllRulePathsExist() {
  for (const Rule& rule : kRules) {
    const Descriptor* descriptor = proto::ExperimentConfig::descriptor();
    const FieldDescriptor* field = nullptr;
    std::istringstream parts(rule.path);
    std::string part;
    while (std::getline(parts, part, '.')) {
      if (descriptor == nullptr) return false;
      field = descriptor->FindFieldByName(part);
      if (field == nullptr) return false;
      descriptor = field->message_type();
    }
    switch (field->cpp_type()) {
      case FieldDescriptor::CPPTYPE_DOUBLE:
      case FieldDescriptor::CPPTYPE_FLOAT:
      case FieldDescriptor::CPPTYPE_INT32:
      case FieldDescriptor::CPPTYPE_INT64:
      case FieldDescriptor::CPPTYPE_UINT32:
      case FieldDescriptor::CPPTYPE_UINT64:
        break;
      default:
        return false;
    }
  }
  return true;
}

}  // namespace pse::config
