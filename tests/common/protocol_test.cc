// The protocol's tables (common/protocol.h) against the contract itself: idl/parasim.idl is read
// as text and each enum's enumerators, in order, must be exactly the table's IDL names.
#include "common/protocol.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "common/status.h"

namespace parasim::protocol {
namespace {

// enum Name { A, B, // comment\n C }; -> {"Name": ["A", "B", "C"]}; a leading '_' (IDL escape)
// is dropped, as the IDL compiler does.
std::map<std::string, std::vector<std::string>> ReadIdlEnums(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::string idl = std::regex_replace(text.str(), std::regex("//[^\n]*"), "");
  std::map<std::string, std::vector<std::string>> enums;
  const std::regex enum_re(R"(enum\s+(\w+)\s*\{([^}]*)\})");
  for (auto it = std::sregex_iterator(idl.begin(), idl.end(), enum_re);
       it != std::sregex_iterator(); ++it) {
    std::vector<std::string>& names = enums[(*it)[1]];
    const std::string body = (*it)[2];
    const std::regex name_re(R"(\w+)");
    for (auto n = std::sregex_iterator(body.begin(), body.end(), name_re);
         n != std::sregex_iterator(); ++n) {
      std::string name = n->str();
      if (name[0] == '_') name.erase(0, 1);
      names.push_back(name);
    }
  }
  return enums;
}

template <typename Enum>
std::vector<std::string> TableNames() {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < kCount<Enum>; ++i) names.push_back(IdlName(static_cast<Enum>(i)));
  return names;
}

class ProtocolTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { enums_ = ReadIdlEnums(PARASIM_SOURCE_DIR "/idl/parasim.idl"); }
  static std::map<std::string, std::vector<std::string>> enums_;
};
std::map<std::string, std::vector<std::string>> ProtocolTest::enums_;

TEST_F(ProtocolTest, TheIdlHasTheEightEnumerationsOfTheTables) {
  std::vector<std::string> idl_enums;
  for (const auto& [name, values] : enums_) idl_enums.push_back(name);
  EXPECT_EQ(idl_enums,
            (std::vector<std::string>{"ClockMode", "CommandKind", "EventKind", "ParachuteStatus",
                                      "ReplyCode", "SensorKind", "SessionStatus", "UntilKind"}));
}

TEST_F(ProtocolTest, EveryTableListsTheIdlEnumeratorsInTheIdlOrder) {
  EXPECT_EQ(TableNames<ParachuteStatus>(), enums_["ParachuteStatus"]);
  EXPECT_EQ(TableNames<ClockMode>(), enums_["ClockMode"]);
  EXPECT_EQ(TableNames<SessionStatus>(), enums_["SessionStatus"]);
  EXPECT_EQ(TableNames<EventKind>(), enums_["EventKind"]);
  EXPECT_EQ(TableNames<CommandKind>(), enums_["CommandKind"]);
  EXPECT_EQ(TableNames<SensorKind>(), enums_["SensorKind"]);
  EXPECT_EQ(TableNames<UntilKind>(), enums_["UntilKind"]);
  EXPECT_EQ(TableNames<StatusCode>(), enums_["ReplyCode"]);
}

TEST_F(ProtocolTest, NamesParseBackAndUnknownNumbersAreRefused) {
  EXPECT_EQ(FromIdlName<EventKind>("PARACHUTE_DEPLOYED"), EventKind::kParachuteDeployed);
  EXPECT_EQ(FromIdlName<CommandKind>("SET"), CommandKind::kSet);
  EXPECT_EQ(FromIdlName<ClockMode>("lockstep"), std::nullopt);  // exact spelling only
  EXPECT_TRUE(IsValid<EventKind>(14));                          // RUN_FINISHED, the last
  EXPECT_FALSE(IsValid<EventKind>(15));
  EXPECT_FALSE(IsValid<EventKind>(-1));
  EXPECT_STREQ(StatusCodeName(StatusCode::kSessionFaulted), "SESSION_FAULTED");
  EXPECT_STREQ(StatusCodeName(static_cast<StatusCode>(99)), "UNKNOWN");
  for (std::size_t i = 0; i < kCount<StatusCode>; ++i) {
    EXPECT_NE(Meaning(static_cast<StatusCode>(i)), nullptr);
  }
}

}  // namespace
}  // namespace parasim::protocol
