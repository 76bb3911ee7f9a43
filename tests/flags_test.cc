#include "core/flags.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace pse {
namespace {

Flags MakeFlags() {
  Flags flags("pse test", "A test command.");
  flags.String("out", "runs", "output folder").Int("steps", 100, "steps").Double("level", 0.5, "noise").Bool("json", "json output");
  return flags;
}

TEST(FlagsTest, ParsesAllForms) {
  Flags flags = MakeFlags();
  ASSERT_TRUE(flags.Parse({"a.pbtxt", "--out", "x", "--steps=7", "--level", "2.5", "--json"}));
  EXPECT_EQ(flags.GetString("out"), "x");
  EXPECT_EQ(flags.GetInt("steps"), 7);
  EXPECT_DOUBLE_EQ(flags.GetDouble("level"), 2.5);
  EXPECT_TRUE(flags.GetBool("json"));
  ASSERT_EQ(flags.positional().size(), 1u);
  EXPECT_EQ(flags.positional()[0], "a.pbtxt");
  EXPECT_TRUE(flags.WasSet("out"));
}

TEST(FlagsTest, DefaultsApply) {
  Flags flags = MakeFlags();
  ASSERT_TRUE(flags.Parse({}));
  EXPECT_EQ(flags.GetString("out"), "runs");
  EXPECT_EQ(flags.GetInt("steps"), 100);
  EXPECT_FALSE(flags.GetBool("json"));
  EXPECT_FALSE(flags.WasSet("out"));
}

TEST(FlagsTest, BadFlagsNameTheFlag) {
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"--stepz", "3"}, {"--steps", "many"}, {"--steps"}, {"--json=maybe"}}) {
    Flags flags = MakeFlags();
    try {
      flags.Parse(args);
      FAIL() << "accepted " << args[0];
    } catch (const Error& e) {
      const std::string name = args[0].substr(0, args[0].find('='));
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(FlagsTest, HelpListsFlagsAndStops) {
  Flags flags = MakeFlags();
  EXPECT_FALSE(flags.Parse({"--help"}));
  EXPECT_NE(flags.Usage().find("--steps"), std::string::npos);
  EXPECT_NE(flags.Usage().find("default: 100"), std::string::npos);
}

}  // namespace
}  // namespace pse
