// The numeric flag checks (common/cli_checks.h) through a real CLI11 parse, as the programs use
// them.
#include "common/cli_checks.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace parasim::cli {
namespace {

// Parses `--x VALUE` with `check` on a double option: "" if accepted, else CLI11's message.
std::string Parse(const CLI::Validator& check, const std::string& value) {
  CLI::App app{"test"};
  double x = -7;
  app.add_option("--x", x)->check(check);
  std::vector<std::string> args = {value, "--x"};  // CLI11 takes them in reverse order
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}

TEST(CliChecksTest, PositiveTakesFiniteNumbersAboveZeroOnly) {
  for (const char* ok : {"1", "0.02", "1e-9", "3600", "+2.5"}) {
    EXPECT_EQ(Parse(kPositive, ok), "") << ok;
  }
  for (const char* bad : {"0", "-0", "-1", "nan", "NaN", "inf", "-inf", "1e999", "abc", "2s"}) {
    EXPECT_EQ(Parse(kPositive, bad),
              std::string("--x: `") + bad + "` is not allowed: a finite number greater than 0")
        << bad;
  }
}

TEST(CliChecksTest, NonNegativeTakesZeroToo) {
  for (const char* ok : {"0", "-0", "0.5", "12"}) EXPECT_EQ(Parse(kNonNegative, ok), "") << ok;
  for (const char* bad : {"-1e-300", "nan", "inf", "x"}) {
    EXPECT_EQ(Parse(kNonNegative, bad),
              std::string("--x: `") + bad + "` is not allowed: a finite number, 0 or more")
        << bad;
  }
}

}  // namespace
}  // namespace parasim::cli
