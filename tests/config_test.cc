#include "core/config/config.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/config/validate.h"
#include "core/error.h"
#include "tools/variants.h"
#include "tests/util/test_util.h"

namespace pse::config {
namespace {

// Parses `text` and returns the ConfigError it must raise.
ConfigError ErrorOf(const std::string& text, const std::string& file = "test.pbtxt") {
  try {
    ParseConfig(text, file);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return ConfigError("", 0, "", "");
}

TEST(ConfigTest, EveryShippedConfigIsValid) {
  for (const char* name : {"formation_change", "navigation", "predator_prey", "tiny"}) {
    const auto config = LoadConfig(testing::SourcePath(std::string("configs/") + name + ".pbtxt"));
    EXPECT_FALSE(config.run_id().empty()) << name;
  }
}

TEST(ConfigTest, DefaultsComeFromTheSchema) {
  const proto::ExperimentConfig config = ParseConfig("", "empty.pbtxt");
  EXPECT_EQ(config.run_id(), "local");
  EXPECT_EQ(config.task(), proto::FORMATION_CHANGE);
  EXPECT_DOUBLE_EQ(config.mappo().gae_lambda(), 0.95);
  EXPECT_DOUBLE_EQ(config.mappo().huber_delta(), 10.0);
  EXPECT_DOUBLE_EQ(config.mappo().adam_eps(), 1e-5);
  EXPECT_EQ(config.mappo().chunk_length(), 10u);
  EXPECT_DOUBLE_EQ(config.off_policy().epsilon_end(), 0.05);
  EXPECT_EQ(config.off_policy().buffer_episodes(), 5000u);
  EXPECT_DOUBLE_EQ(config.symmetry().se_coefficient(), 0.5);
}

TEST(ConfigTest, EffectiveTextShowsDefaultsAndParsesBack) {
  const auto config = ParseConfig("level: 3\nmappo { actor_lr: 0.001 }\n", "x.pbtxt");
  const std::string text = EffectiveConfigText(config);
  EXPECT_NE(text.find("gae_lambda: 0.95"), std::string::npos) << text;
  EXPECT_NE(text.find("level: 3"), std::string::npos) << text;
  const auto again = ParseConfig(text, "again.pbtxt");
  EXPECT_EQ(EffectiveConfigText(again), text);
  EXPECT_DOUBLE_EQ(again.level(), 3.0);
  EXPECT_DOUBLE_EQ(again.mappo().actor_lr(), 0.001);
}

TEST(ConfigTest, UnknownFieldNamesFileLineAndField) {
  const ConfigError e = ErrorOf("run_id: \"a\"\nlevel: 1\nlerning_rate: 3\n", "fc.pbtxt");
  EXPECT_EQ(e.file(), "fc.pbtxt");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.field(), "lerning_rate");
  EXPECT_NE(std::string(e.what()).find("fc.pbtxt:3"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("lerning_rate"), std::string::npos) << e.what();
}

TEST(ConfigTest, UnknownNestedFieldNamesItsLine) {
  const ConfigError e = ErrorOf("mappo {\n  actor_lr: 0.1\n  epochs: 3\n}\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.field(), "epochs");
}

TEST(ConfigTest, SecurityWithoutItsFilesNamesTheBlock) {
  const ConfigError e = ErrorOf("run_id: \"a\"\nbus {\n  security { role: \"actor\" }\n}\n");
  EXPECT_EQ(e.field(), "bus.security");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(std::string(e.what()).find("pse security init"), std::string::npos) << e.what();
}

TEST(ConfigTest, ALearnerGroupThatCannotTrainTheConfigIsRefusedNamingWhy) {
  const ConfigError fresh = ErrorOf("mappo { batch: FRESH }\nservices {\n  learners: 2\n}\n");
  EXPECT_EQ(fresh.field(), "services.learners");
  EXPECT_NE(std::string(fresh.what()).find("needs mappo.batch: FIXED"), std::string::npos) << fresh.what();
  const ConfigError qmix = ErrorOf("algorithm: QMIX\nservices { learners: 2 }\n");
  EXPECT_NE(std::string(qmix.what()).find("trains MAPPO only"), std::string::npos) << qmix.what();
  EXPECT_NO_THROW(ParseConfig("mappo { batch: FRESH }\nservices { learners: 1 }\n", "one.pbtxt"));
  // The same words where a flag sets the count (pse up --learners, pse-learner --learners).
  const std::string why = LearnerGroupRefusal(ParseConfig("mappo { batch: FRESH }\n", "f.pbtxt"), 2);
  ASSERT_FALSE(why.empty());
  EXPECT_NE(std::string(fresh.what()).find(why), std::string::npos) << fresh.what();
  EXPECT_EQ(LearnerGroupRefusal(ParseConfig("mappo { batch: FRESH }\n", "f.pbtxt"), 1), "");
}

TEST(ConfigTest, WrongTypeNamesTheField) {
  const ConfigError e = ErrorOf("task: NAVIGATION\nlevel: \"high\"\n");
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.field(), "level");
}

TEST(ConfigTest, UnknownEnumValueNamesTheField) {
  const ConfigError e = ErrorOf("\n\ntask: SOCCER\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_EQ(e.field(), "task");
}

struct RangeCase {
  const char* text;
  int line;
  const char* field;
};

class ConfigRangeTest : public ::testing::TestWithParam<RangeCase> {};

TEST_P(ConfigRangeTest, OutOfRangeNamesFileLineAndField) {
  const RangeCase& c = GetParam();
  const ConfigError e = ErrorOf(c.text, "r.pbtxt");
  EXPECT_EQ(e.line(), c.line) << e.what();
  EXPECT_EQ(e.field(), c.field) << e.what();
  EXPECT_NE(std::string(e.what()).find("r.pbtxt:" + std::to_string(c.line)), std::string::npos)
      << e.what();
}

INSTANTIATE_TEST_SUITE_P(
    Fields, ConfigRangeTest,
    ::testing::Values(
        RangeCase{"task: NAVIGATION\nmappo {\n  actor_lr: -0.001\n}\n", 3, "mappo.actor_lr"},
        RangeCase{"level: -1\n", 1, "level"},
        RangeCase{"symmetry { beta_augment: -0.5 }\n", 1, "symmetry.beta_augment"},
        RangeCase{"\nsymmetry {\n\n  d_threshold: 1.5\n}\n", 4, "symmetry.d_threshold"},
        RangeCase{"services {\n  actors: 0\n}\n", 2, "services.actors"},
        RangeCase{"mappo { gamma: 1.2 }\n", 1, "mappo.gamma"},
        RangeCase{"mappo { hidden_sizes: 64\n hidden_sizes: 0 }\n", 2, "mappo.hidden_sizes"},
        RangeCase{"bus { dds_domain: 231 }\n", 1, "bus.dds_domain"},
        RangeCase{"services { replay_metrics_port: 70000 }\n", 1, "services.replay_metrics_port"},
        RangeCase{"run_id: \"a b\"\n", 1, "run_id"},
        RangeCase{"variant: VARIANT_UNSPECIFIED\n", 1, "variant"},
        RangeCase{"off_policy {\n epsilon_start: 0.1\n epsilon_end: 0.5\n}\n", 3, "off_policy.epsilon_end"},
        RangeCase{"level: nan\n", 1, "level"},
        RangeCase{"algorithm: QMIX\nservices {\n  learners: 2\n}\n", 3, "services.learners"},
        RangeCase{"services { learner_rendezvous_port: 0 }\n", 1, "services.learner_rendezvous_port"},
        RangeCase{"mappo {\n  warm_start { iterations: 4 epochs: 0 }\n}\n", 2, "mappo.warm_start.epochs"},
        RangeCase{"algorithm: MADDPG\nmappo {\n  warm_start { iterations: 4 }\n}\n", 3, "mappo.warm_start.iterations"},
        RangeCase{"algorithm: QMIX\nsymmetry {\n  augment: IN_PLACE\n}\n", 3, "symmetry.augment"},
        RangeCase{"algorithm: MADDPG\nsymmetry { copy_anchor: COPY }\n", 2, "symmetry.copy_anchor"},
        RangeCase{"algorithm: QMIX\nservices {\n  actor_lanes: 2\n}\n", 3, "services.actor_lanes"},
        RangeCase{"services { actor_lanes: 3 }\n", 1, "services.actor_lanes"},
        RangeCase{"symmetry {\n  in_place_lr_scale: 2\n}\n", 2, "symmetry.in_place_lr_scale"},  // JOIN.
        RangeCase{"symmetry { augment: IN_PLACE in_place_lr_scale: 0 }\n", 1, "symmetry.in_place_lr_scale"},
        RangeCase{"symmetry {\n  join_at_most: 1\n}\n", 2, "symmetry.join_at_most"},  // JOIN.
        RangeCase{"symmetry {\n  window: 8\n  min_samples: 9\n}\n", 3, "symmetry.min_samples"}));

TEST(ConfigTest, EveryRuleNamesANumericField) { EXPECT_TRUE(AllRulePathsExist()); }

TEST(ConfigTest, MissingFileIsAClearError) {
  try {
    LoadConfig("/nonexistent/pse.pbtxt");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/pse.pbtxt"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

// A --variant means the same on any config: navigation ships in-place PSE at
// scaled rates that joins a lone element's copy; every variant resets those.
TEST(VariantTest, EveryVariantSetsAllTheSymmetryFieldsAndConfigKeepsThem) {
  const proto::ExperimentConfig shipped = LoadConfig(testing::SourcePath("configs/navigation.pbtxt"));
  ASSERT_EQ(shipped.symmetry().augment(), proto::SymmetryConfig::IN_PLACE);
  ASSERT_GT(shipped.symmetry().in_place_lr_scale(), 1.0);
  ASSERT_EQ(shipped.symmetry().join_at_most(), 1u);
  // A second start that differs in every field a variant sets.
  proto::ExperimentConfig scrambled = shipped;
  scrambled.set_variant(proto::SE);
  proto::SymmetryConfig& sym = *scrambled.mutable_symmetry();
  sym.set_group(proto::SymmetryConfig::C4);
  sym.set_per_element_lambda(false);
  sym.set_element_draw(proto::SymmetryConfig::UNIFORM);
  sym.set_copies(3);
  sym.set_augment(proto::SymmetryConfig::JOIN);
  sym.set_copy_anchor(proto::SymmetryConfig::COPY);
  sym.set_in_place_lr_scale(1.0);
  sym.set_join_at_most(0);
  for (const char* name : {"baseline", "se", "pse", "pse-d4", "pse-in-place"}) {
    proto::ExperimentConfig c = shipped, other = scrambled;
    tools::ApplyVariant(name, &c);
    tools::ApplyVariant(name, &other);
    EXPECT_EQ(c.variant(), other.variant()) << name;
    EXPECT_EQ(c.symmetry().SerializeAsString(), other.symmetry().SerializeAsString()) << name;
    EXPECT_EQ(c.symmetry().join_at_most(), 0u) << name;
    EXPECT_EQ(c.symmetry().in_place_lr_scale(), 1.0) << name;
    EXPECT_EQ(other.symmetry().copy_anchor(), proto::SymmetryConfig::SAMPLE) << name;
    const bool in_place = std::string(name) == "pse-in-place";
    EXPECT_EQ(other.symmetry().augment(), in_place ? proto::SymmetryConfig::IN_PLACE : proto::SymmetryConfig::JOIN) << name;
    EXPECT_NO_THROW(ParseConfig(EffectiveConfigText(c), name)) << name;  // A config the validator takes.
  }
  proto::ExperimentConfig baseline = shipped, se = shipped;
  tools::ApplyVariant("baseline", &baseline);
  tools::ApplyVariant("se", &se);
  EXPECT_EQ(baseline.variant(), proto::BASELINE);
  EXPECT_EQ(se.variant(), proto::SE);
  proto::ExperimentConfig d4 = scrambled;  // Its variant SE and group C4: both must change.
  tools::ApplyVariant("pse-d4", &d4);
  EXPECT_EQ(d4.variant(), proto::PSE);
  EXPECT_EQ(d4.symmetry().group(), proto::SymmetryConfig::D4);
  EXPECT_EQ(d4.symmetry().copies(), 0u);  // Every element in C1.
  EXPECT_EQ(d4.symmetry().element_draw(), proto::SymmetryConfig::BY_LAMBDA);
  proto::ExperimentConfig paper = shipped;
  tools::ApplyVariant("pse", &paper);
  EXPECT_EQ(paper.symmetry().group(), proto::SymmetryConfig::C4);
  EXPECT_FALSE(paper.symmetry().per_element_lambda());
  EXPECT_EQ(paper.symmetry().copies(), 1u);
  proto::ExperimentConfig own = shipped;
  tools::ApplyVariant("config", &own);
  EXPECT_EQ(own.SerializeAsString(), shipped.SerializeAsString());
  proto::ExperimentConfig wildlife = shipped;
  tools::ApplyVariant("eq-mpn", &wildlife);
  EXPECT_EQ(wildlife.mappo().network(), proto::EQ_MPN);
  EXPECT_EQ(wildlife.variant(), proto::BASELINE);
  proto::ExperimentConfig mpn_pse = shipped;
  tools::ApplyVariant("mpn-pse", &mpn_pse);
  EXPECT_EQ(mpn_pse.mappo().network(), proto::MPN);
  EXPECT_EQ(mpn_pse.variant(), proto::PSE);
  EXPECT_EQ(mpn_pse.symmetry().group(), proto::SymmetryConfig::C4);

  proto::ExperimentConfig unknown = shipped;
  try {
    tools::ApplyVariant("pse-everything", &unknown);
    FAIL() << "took an unknown variant";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown variant 'pse-everything'"), std::string::npos) << e.what();
  }
  proto::ExperimentConfig qmix = shipped;
  qmix.set_algorithm(proto::QMIX);
  try {
    tools::ApplyVariant("pse-in-place", &qmix);
    FAIL() << "replaced samples in place for QMIX";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("replaces samples in MAPPO's update"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pse::config
