// Key expressions: Zenoh's semantics, validation, and the DDS partition mapping.
#include "common/key_expr.h"

#include <fnmatch.h>

#include <algorithm>
#include <bitset>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace parasim {
namespace {

KeyExpr K(const std::string& text) { return KeyExpr(text); }

bool AnyPartitionMatches(const KeyExpr& pattern, const KeyExpr& key) {
  const std::string partition = WriterPartition(key);
  for (const std::string& p : ReaderPartitions(pattern)) {
    if (fnmatch(p.c_str(), partition.c_str(), 0) == 0) return true;
  }
  return false;
}

struct MatchRow {
  const char* pattern;
  const char* key;
  bool expected;
};

// Zenoh semantics: '*' is exactly one level, '**' any number of levels including zero.
// Rows marked "fnmatch: yes" are the ones where fnmatch(pattern, key, 0) would say the opposite.
const MatchRow kMatchTable[] = {
    {"parasim/srv1/s42/state", "parasim/srv1/s42/state", true},
    {"parasim/srv1/s42/state", "parasim/srv1/s43/state", false},
    {"parasim/srv1/s4", "parasim/srv1/s42", false},
    {"parasim/srv1/s42", "parasim/srv1/s4", false},
    {"Parasim/srv1", "parasim/srv1", false},  // case-sensitive
    {"parasim/*/state", "parasim/a/state", true},
    {"parasim/*/state", "parasim/a/b/state", false},  // fnmatch: yes
    {"parasim/*/state", "parasim/state", false},
    {"parasim/**/state", "parasim/state", true},  // fnmatch: no ('/' twice)
    {"parasim/**/state", "parasim/a/state", true},
    {"parasim/**/state", "parasim/a/b/state", true},
    {"parasim/**/state", "parasim/a/b/events", false},
    {"parasim/**", "parasim", true},  // trailing '**' matches zero levels; fnmatch: no
    {"parasim/**", "parasim/a", true},
    {"parasim/**", "parasim/a/b/c", true},
    {"parasim/**", "parasimx", false},
    {"parasim/**", "other/parasim", false},
    {"**", "a", true},
    {"**", "a/b/c/d", true},
    {"*", "a", true},
    {"*", "a/b", false},  // fnmatch: yes
    {"*/*", "a/b", true},
    {"*/*", "a", false},
    {"*/*", "a/b/c", false},  // fnmatch: yes
    {"parasim/srv1/*", "parasim/srv1/s1", true},
    {"parasim/srv1/*", "parasim/srv1/s1/state", false},  // fnmatch: yes
    {"parasim/srv1/*", "parasim/srv1", false},
    {"*/s1/state", "parasim/srv1/s1/state", false},  // fnmatch: yes
    {"parasim/*/s1/state", "parasim/srv1/s1/state", true},
    {"parasim/*/*/state", "parasim/srv1/state", false},
    {"**/state", "state", true},  // leading '**' matches zero levels; fnmatch: no
    {"**/state", "a/b/state", true},
    {"**/state", "a/b/state/x", false},
    {"a/**/b", "a/b", true},  // fnmatch: no
    {"a/**/b", "a/x/y/b", true},
    {"a/**/b", "a/x/y/c", false},
    {"a/**/b/**/c", "a/b/c", true},  // fnmatch: no
    {"a/**/b/**/c", "a/x/b/y/z/c", true},
    {"a/**/b/**/c", "a/c/b", false},
    {"*/**", "a", true},  // one or more levels (canon form of "**/*"); fnmatch: no
    {"*/**", "a/b/c", true},
    {"a/*/**", "a", false},
    {"a/*/**", "a/b", true},
    {"a.b-c_d/*", "a.b-c_d/x", true},
    {"a/*/c", "a/b/c", true},
    {"a/*/c", "a/b/b/c", false},  // fnmatch: yes
};

TEST(KeyExprTest, MatchTableHasZenohSemantics) {
  int fnmatch_differs = 0;
  for (const MatchRow& row : kMatchTable) {
    const KeyExpr pattern = K(row.pattern);
    const KeyExpr key = K(row.key);
    ASSERT_TRUE(key.IsConcrete()) << row.key;
    EXPECT_EQ(Matches(pattern, key), row.expected) << row.pattern << " vs " << row.key;
    // For a concrete key, matching, intersection and inclusion coincide.
    EXPECT_EQ(Intersects(pattern, key), row.expected) << row.pattern << " vs " << row.key;
    EXPECT_EQ(Intersects(key, pattern), row.expected) << row.key << " vs " << row.pattern;
    EXPECT_EQ(Includes(pattern, key), row.expected) << row.pattern << " vs " << row.key;
    if ((fnmatch(row.pattern, row.key, 0) == 0) != row.expected) ++fnmatch_differs;
  }
  EXPECT_GE(sizeof(kMatchTable) / sizeof(kMatchTable[0]), 30u);
  // The table exercises the cases where plain fnmatch would be wrong, both ways.
  EXPECT_GE(fnmatch_differs, 12);
}

TEST(KeyExprTest, BriefCases) {
  EXPECT_FALSE(Matches(K("parasim/*/state"), K("parasim/a/b/state")));
  EXPECT_TRUE(Matches(K("parasim/**/state"), K("parasim/state")));
  EXPECT_TRUE(Matches(K("parasim/**/state"), K("parasim/a/b/state")));
  EXPECT_TRUE(Matches(K("parasim/srv1/**"), K("parasim/srv1")));
  // The fnmatch Fast DDS uses says the opposite for the first one.
  EXPECT_EQ(fnmatch("parasim/*/state", "parasim/a/b/state", 0), 0);
}

struct PairRow {
  const char* a;
  const char* b;
  bool expected;
};

// Intersections of two patterns; examples from Zenoh's key-expression specification and ours.
const PairRow kIntersectTable[] = {
    {"a/*/b", "a/c/b", true},
    {"a/*/b", "*/a/b", true},
    {"a/*/b", "*/*/*", true},
    {"a/*/b", "a/*/c", false},
    {"a/*/b", "b/*/a", false},
    {"a/*/b", "a/hi/there/b", false},
    {"a/*/b", "a/hi/*/b", false},
    {"a/**/b", "**/b", true},
    {"a/**/b", "a/**", true},
    {"a/**/b", "a/**/b/c", false},
    {"**", "a", true},
    {"**", "**", true},
    {"a/**", "b/**", false},
    {"**/a/**", "**/b/**", true},  // a/b
    {"*/a/**", "**/b/*", true},    // x/a/b/y
    {"parasim/*/s1/state", "parasim/srv1/*/state", true},
    {"parasim/*/state", "parasim/*/*/state", false},
    {"parasim/**/state", "parasim/*/*/state", true},
    {"*/**", "a", true},
    {"a/*/**", "a", false},
    {"*", "*/*", false},
};

TEST(KeyExprTest, IntersectsIsZenohsAndSymmetric) {
  for (const PairRow& row : kIntersectTable) {
    EXPECT_EQ(Intersects(K(row.a), K(row.b)), row.expected) << row.a << " ^ " << row.b;
    EXPECT_EQ(Intersects(K(row.b), K(row.a)), row.expected) << row.b << " ^ " << row.a;
  }
}

// a includes b: every key of b is a key of a.
const PairRow kIncludeTable[] = {
    {"a/**/b", "a/b", true},
    {"a/**/b", "a/**/b/b", true},
    {"a/**/b", "a/*/b", true},
    {"a/**/b", "a/*/*/b", true},
    {"a/**/b", "a/*/**/b", true},
    {"a/**/b", "a/**/c/**/b", true},
    {"a/**/b", "**/b", false},
    {"a/**/b", "a/**", false},
    {"a/*/b", "a/c/b", true},
    {"a/*/b", "a/*/b", true},
    {"a/*/b", "a/**/b", false},
    {"**", "a/*/**", true},
    {"*", "**", false},
    {"*/**", "*", true},
    {"*", "*/**", false},
    {"parasim/srv1/*", "parasim/srv1/s1", true},
    {"parasim/srv1/s1", "parasim/srv1/*", false},
    // b's '**' facing a's '*': still included, level-by-level alignment would say no.
    {"*/*/**", "**/a/a", true},
    {"*/**", "**/a", true},
    {"*/*/**", "**/a", false},
    // Keys have at least one level, so "**" and "*/**" denote the same set.
    {"*/**", "**", true},
    {"**", "*/**", true},
};

TEST(KeyExprTest, IncludesIsZenohs) {
  for (const PairRow& row : kIncludeTable) {
    EXPECT_EQ(Includes(K(row.a), K(row.b)), row.expected) << row.a << " includes " << row.b;
    if (row.expected) {
      EXPECT_TRUE(Intersects(K(row.a), K(row.b))) << row.a << " ^ " << row.b;
    }
  }
}

struct InvalidRow {
  std::string text;
  std::string message_part;
};

TEST(KeyExprTest, InvalidExpressionsAreRejectedWithAReason) {
  const InvalidRow rows[] = {
      {"", "it is empty"},
      {"/a", "level 1 is empty (a leading '/')"},
      {"a/", "level 2 is empty (a trailing '/')"},
      {"a//b", "level 2 is empty ('//')"},
      {"a*", "'*' and '**' must be whole levels"},
      {"*a/b", "level 1 '*a' mixes '*'"},
      {"a/***", "level 2 '***' mixes '*'"},
      {"a/$*", "contains '$' at character 1"},
      {"a/b?c", "contains '?' at character 2"},
      {"a/#", "contains '#'"},
      {"a/@x", "contains '@'"},
      {"a b", "contains a space"},
      {"a/[x]", "contains '['"},
      {"a\\b", "contains '\\'"},
      {"caf\xc3\xa9", "contains byte 0xc3 at character 4"},
      {"a\tb", "contains byte 0x09"},
      {"**/**", "'**/**', which is not in canon form: write a single '**'"},
      {"a/**/*", "levels 2 and 3 are '**/*', which is not in canon form: write '*/**'"},
      {"a/" + std::string(65, 'x'),
       "level 2 '" + std::string(65, 'x') + "' is 65 characters long, at most 64"},
      {std::string(128, 'a') + "/" + std::string(127, 'b'), ""},  // 256 characters
  };
  for (const InvalidRow& row : rows) {
    const StatusOr<KeyExpr> parsed = KeyExpr::Parse(row.text);
    ASSERT_FALSE(parsed.ok()) << "accepted '" << row.text << "'";
    EXPECT_EQ(parsed.status().code(), StatusCode::kInvalidArgument);
    const std::string& message = parsed.status().message();
    EXPECT_EQ(message.rfind("invalid key expression '" + row.text + "': ", 0), 0u) << message;
    EXPECT_NE(message.find(row.message_part), std::string::npos)
        << "'" << row.text << "': " << message;
    EXPECT_THROW(KeyExpr{row.text}, std::invalid_argument) << row.text;
  }
  const StatusOr<KeyExpr> long_one =
      KeyExpr::Parse(std::string(128, 'a') + "/" + std::string(127, 'b'));
  EXPECT_NE(long_one.status().message().find("256 characters long, at most 255"), std::string::npos)
      << long_one.status().message();
}

TEST(KeyExprTest, ValidExpressionsParse) {
  for (const char* text :
       {"a", "*", "**", "parasim/srv1/s42/state", "*/**", "a/**/b/**/c", "A.b-C_9/x", "**/a"}) {
    const StatusOr<KeyExpr> parsed = KeyExpr::Parse(text);
    ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
    EXPECT_EQ(parsed->str(), text);
  }
  EXPECT_TRUE(K("parasim/srv1/s42/state").IsConcrete());
  EXPECT_FALSE(K("parasim/*/s42/state").IsConcrete());
  EXPECT_FALSE(K("parasim/**").IsConcrete());
  EXPECT_EQ(K("a/**/b").levels(), (std::vector<std::string>{"a", "**", "b"}));
  EXPECT_TRUE(KeyExpr::Parse(std::string(64, 'x')).ok());
  const std::string chunk(63, 'c');
  EXPECT_TRUE(KeyExpr::Parse(chunk + "/" + chunk + "/" + chunk + "/" + chunk).ok());  // 255
}

TEST(KeyExprTest, MatchesRefusesAPatternAsKey) {
  EXPECT_THROW(Matches(K("a/*"), K("a/*")), std::invalid_argument);
}

TEST(KeyExprTest, IdentifiersAndSessionKeys) {
  EXPECT_TRUE(ValidateChunk("s42", "session id").ok());
  const Status bad = ValidateChunk("s/42", "session id");
  EXPECT_EQ(bad.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.message().find("invalid session id 's/42': it contains '/'"), std::string::npos)
      << bad.message();
  EXPECT_FALSE(ValidateChunk("", "server id").ok());
  EXPECT_FALSE(ValidateChunk("*", "server id").ok());
  EXPECT_FALSE(ValidateChunk(std::string(65, 'a'), "server id").ok());
  // Identifiers are file names too: a level like ".." is a key level but never an id.
  EXPECT_TRUE(KeyExpr::Parse("parasim/../state").ok());
  EXPECT_FALSE(ValidateChunk("..", "session id").ok());
  EXPECT_FALSE(ValidateChunk(".hidden", "session id").ok());

  const StatusOr<KeyExpr> key = SessionKey("srv1", "s42", kStateStream);
  ASSERT_TRUE(key.ok());
  EXPECT_EQ(key->str(), "parasim/srv1/s42/state");
  EXPECT_EQ(ServerKey("srv1", kCommandStream)->str(), "parasim/srv1/command");
  EXPECT_FALSE(SessionKey("srv1", "**", kStateStream).ok());
  EXPECT_FALSE(ServerKey("a b", kServerInfoStream).ok());
}

TEST(KeyExprTest, WriterPartitionIsTheRootAndTheServer) {
  EXPECT_EQ(WriterPartition(K("parasim/srv1/s42/state")), "parasim/srv1");
  EXPECT_EQ(WriterPartition(K("parasim/srv1/command")), "parasim/srv1");
  EXPECT_EQ(WriterPartition(K("a/b/c/d/e")), "a/b");
  EXPECT_THROW(WriterPartition(K("a/b")), std::invalid_argument);
  EXPECT_THROW(WriterPartition(K("a")), std::invalid_argument);
  EXPECT_THROW(WriterPartition(K("a/*/b")), std::invalid_argument);
}

TEST(KeyExprTest, ReaderPartitions) {
  using V = std::vector<std::string>;
  EXPECT_EQ(ReaderPartitions(K("parasim/srv1/s42/state")), V{"parasim/srv1"});
  EXPECT_EQ(ReaderPartitions(K("parasim/srv1/*/state")), V{"parasim/srv1"});
  EXPECT_EQ(ReaderPartitions(K("parasim/srv1/**")), V{"parasim/srv1"});
  EXPECT_EQ(ReaderPartitions(K("parasim/srv1/server")), V{"parasim/srv1"});
  EXPECT_EQ(ReaderPartitions(K("parasim/*/*/state")), V{"parasim/*"});
  EXPECT_EQ(ReaderPartitions(K("*/srv1/*/state")), V{"*/srv1"});
  // '**' in the server's place may stand for any number of levels.
  EXPECT_EQ(ReaderPartitions(K("parasim/**/state")), V{"parasim/*"});
  EXPECT_EQ(ReaderPartitions(K("parasim/**/s1/state")), V{"parasim/*"});
  EXPECT_EQ(ReaderPartitions(K("parasim/**")), V{"parasim/*"});
  EXPECT_EQ(ReaderPartitions(K("**/s1/state")), V{"*"});
  EXPECT_EQ(ReaderPartitions(K("**")), V{"*"});
  EXPECT_EQ(ReaderPartitions(K("*/**")), V{"*/*"});
  // Patterns of one or two levels without '**' match only keys no writer can publish.
  EXPECT_TRUE(ReaderPartitions(K("state")).empty());
  EXPECT_TRUE(ReaderPartitions(K("*")).empty());
  EXPECT_TRUE(ReaderPartitions(K("parasim/srv1")).empty());
  EXPECT_TRUE(ReaderPartitions(K("*/*")).empty());
}

// The allocation-free form the per-sample filters use is Matches on the rebuilt key, and refuses
// ids that are no identifiers, as SessionKey does.
TEST(KeyExprTest, MatchesSessionKeyIsMatchesOfTheRebuiltKey) {
  const std::vector<std::string> patterns = {"parasim/srv1/*/state", "parasim/**",   "**/s1/state",
                                             "parasim/*/s1/*",       "*/srv1/**",    "parasim/srv1/s1",
                                             "parasim/srv1/s1/state/**", "**/server"};
  const std::vector<std::pair<std::string, std::string>> ids = {
      {"srv1", "s1"}, {"srv1", "s2"}, {"srv2", "s1"}, {"srv1", ".."}, {"a b", "s1"}, {"srv1", ""}};
  for (const std::string& text : patterns) {
    const KeyExpr pattern = K(text);
    for (const auto& [server, session] : ids) {
      for (const std::string_view stream : {kStateStream, kEventsStream, kServerInfoStream}) {
        const StatusOr<KeyExpr> key = SessionKey(server, session, stream);
        EXPECT_EQ(MatchesSessionKey(pattern, server, session, stream),
                  key.ok() && Matches(pattern, key.value()))
            << text << " vs " << server << "/" << session << "/" << stream;
        const StatusOr<KeyExpr> server_key = ServerKey(server, stream);
        EXPECT_EQ(MatchesServerKey(pattern, server, stream),
                  server_key.ok() && Matches(pattern, server_key.value()))
            << text << " vs " << server << "/" << stream;
      }
    }
  }
}

// Every (pattern, key) that Matches is also accepted by fnmatch on the partitions, so a reader
// that asks for ReaderPartitions(pattern) and filters with Matches sees exactly Zenoh's set.
TEST(KeyExprTest, ReaderPartitionsAreASupersetOnTheTable) {
  int checked = 0;
  for (const MatchRow& row : kMatchTable) {
    const KeyExpr pattern = K(row.pattern);
    const KeyExpr key = K(row.key);
    if (key.size() < 3 || !Matches(pattern, key)) continue;
    EXPECT_TRUE(AnyPartitionMatches(pattern, key)) << row.pattern << " vs " << row.key;
    ++checked;
  }
  EXPECT_GE(checked, 14);  // the rows whose keys have a server level
  // The single-partition form the brief states: fnmatch(reader pattern, writer partition).
  EXPECT_EQ(fnmatch(ReaderPartitions(K("parasim/srv1/*/state"))[0].c_str(),
                    WriterPartition(K("parasim/srv1/s42/state")).c_str(), 0),
            0);
}

// Exhaustive checks over small alphabets against an independent reference: a '**'-free pattern
// matches a key iff fnmatch(pattern, key, FNM_PATHNAME) does; '**' is expanded into 0..6 '*'
// levels.
class SmallUniverse {
 public:
  SmallUniverse() {
    const std::vector<std::string> symbols = {"a", "b", "*", "**"};
    for (std::size_t n = 1; n <= 3; ++n) Enumerate(symbols, n, "", patterns_, true);
    for (std::size_t n = 1; n <= 6; ++n) Enumerate({"a", "b", "c"}, n, "", keys_, false);
  }
  const std::vector<std::string>& patterns() const { return patterns_; }
  const std::vector<std::string>& keys() const { return keys_; }

 private:
  static void Enumerate(const std::vector<std::string>& symbols, std::size_t n,
                        const std::string& prefix, std::vector<std::string>& out, bool canon) {
    if (n == 0) {
      if (!canon || KeyExpr::Parse(prefix).ok()) out.push_back(prefix);
      return;
    }
    for (const std::string& s : symbols) {
      Enumerate(symbols, n - 1, prefix.empty() ? s : prefix + "/" + s, out, canon);
    }
  }
  std::vector<std::string> patterns_;
  std::vector<std::string> keys_;
};

bool ReferenceMatch(const std::vector<std::string>& levels, std::size_t from, std::string prefix,
                    const std::string& key) {
  if (from == levels.size()) return fnmatch(prefix.c_str(), key.c_str(), FNM_PATHNAME) == 0;
  auto append = [](std::string p, const std::string& level) {
    return p.empty() ? level : p + "/" + level;
  };
  if (levels[from] != "**") {
    return ReferenceMatch(levels, from + 1, append(prefix, levels[from]), key);
  }
  for (int stars = 0; stars <= 6; ++stars) {
    std::string p = prefix;
    for (int i = 0; i < stars; ++i) p = append(p, "*");
    if (ReferenceMatch(levels, from + 1, p, key)) return true;
  }
  return false;
}

TEST(KeyExprTest, ExhaustiveAgainstReferenceAndSuperset) {
  const SmallUniverse u;
  ASSERT_GT(u.patterns().size(), 60u);
  ASSERT_EQ(u.keys().size(), 3u + 9 + 27 + 81 + 243 + 729);
  // matches[p] is the set of keys (indices) pattern p matches.
  std::vector<std::vector<bool>> matches(u.patterns().size());
  int superset_checked = 0;
  for (std::size_t p = 0; p < u.patterns().size(); ++p) {
    const KeyExpr pattern = K(u.patterns()[p]);
    matches[p].resize(u.keys().size());
    for (std::size_t k = 0; k < u.keys().size(); ++k) {
      const KeyExpr key = K(u.keys()[k]);
      const bool m = Matches(pattern, key);
      matches[p][k] = m;
      if (m != ReferenceMatch(pattern.levels(), 0, "", key.str())) {
        ADD_FAILURE() << pattern.str() << " vs " << key.str() << ": Matches says " << m;
      }
      std::vector<std::string_view> levels(key.levels().begin(), key.levels().end());
      if (MatchesLevels(pattern, levels.data(), levels.size()) != m) {
        ADD_FAILURE() << pattern.str() << " vs " << key.str() << ": MatchesLevels says " << !m;
      }
      if (m && key.size() >= 3) {
        ++superset_checked;
        if (!AnyPartitionMatches(pattern, key)) {
          ADD_FAILURE() << "superset broken: " << pattern.str() << " vs " << key.str();
        }
      }
    }
  }
  EXPECT_GT(superset_checked, 10000);
  // Intersects and Includes agree with the key sets they denote.
  for (std::size_t a = 0; a < u.patterns().size(); ++a) {
    for (std::size_t b = 0; b < u.patterns().size(); ++b) {
      bool common = false;
      bool subset = true;
      for (std::size_t k = 0; k < u.keys().size(); ++k) {
        common = common || (matches[a][k] && matches[b][k]);
        subset = subset && (!matches[b][k] || matches[a][k]);
      }
      const KeyExpr pa = K(u.patterns()[a]);
      const KeyExpr pb = K(u.patterns()[b]);
      if (Intersects(pa, pb) != common) {
        ADD_FAILURE() << pa.str() << " ^ " << pb.str() << ": Intersects says " << !common;
      }
      if (Includes(pa, pb) != subset) {
        ADD_FAILURE() << pa.str() << " includes " << pb.str() << ": Includes says " << !subset;
      }
    }
  }
}

}  // namespace
}  // namespace parasim
