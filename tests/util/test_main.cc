// gtest main for every pse test: the strict-log rule — an error logged during
// a test fails it unless the test declared it with ExpectLoggedErrors.
#include <gtest/gtest.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "tests/util/test_util.h"

namespace {

class StrictLogListener : public ::testing::EmptyTestEventListener {
  void OnTestStart(const ::testing::TestInfo&) override { start_ = pse::testing::LoggedErrorCount(); }
  void OnTestEnd(const ::testing::TestInfo&) override {
    const int logged = pse::testing::LoggedErrorCount() - start_;
    if (logged > pse::testing::AllowedLoggedErrors()) {
      ADD_FAILURE() << logged << " error(s) were logged during this test (see stderr)";
    }
  }
  int start_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  auto logger = std::make_shared<spdlog::logger>(
      "test", spdlog::sinks_init_list{std::make_shared<spdlog::sinks::stderr_sink_mt>(),
                                      pse::testing::MakeErrorCountingSink()});
  spdlog::set_default_logger(logger);
  ::testing::UnitTest::GetInstance()->listeners().Append(new StrictLogListener);
  return RUN_ALL_TESTS();
}
