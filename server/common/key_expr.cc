#include "common/key_expr.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <utility>

#include "common/identifier.h"

namespace parasim {
namespace {

constexpr std::string_view kSingleWild = "*";
constexpr std::string_view kDoubleWild = "**";
constexpr const char* kAllowed = "levels are '*', '**' or 1 to 64 characters from [A-Za-z0-9_.-]";

bool IsChunkChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-' || c == '.';
}

std::string Describe(char c) {
  if (c == ' ') return "a space";
  if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) {
    static const char* kHex = "0123456789abcdef";
    const auto u = static_cast<unsigned char>(c);
    return std::string("byte 0x") + kHex[u >> 4] + kHex[u & 0xf];
  }
  return std::string("'") + c + "'";
}

// Checks one non-empty level that is not exactly '*' or '**'; returns "" if it is a valid chunk.
std::string ChunkProblem(std::string_view chunk) {
  if (chunk.size() > KeyExpr::kMaxChunkLength) {
    return "is " + std::to_string(chunk.size()) + " characters long, at most " +
           std::to_string(KeyExpr::kMaxChunkLength) + " are allowed";
  }
  for (std::size_t i = 0; i < chunk.size(); ++i) {
    const char c = chunk[i];
    if (IsChunkChar(c)) continue;
    if (c == '*') {
      return "mixes '*' with other characters; '*' and '**' must be whole levels (the sub-level "
             "wildcard '$*' is not supported)";
    }
    return "contains " + Describe(c) + " at character " + std::to_string(i + 1) + "; " + kAllowed;
  }
  return "";
}

// Zenoh intersection of two level lists, by dynamic programming over (i, j) suffixes.
bool IntersectLevels(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  const std::size_t n = a.size();
  const std::size_t m = b.size();
  // can[i][j]: a[i..] and b[j..] intersect. Filled from the ends.
  std::vector<std::vector<char>> can(n + 1, std::vector<char>(m + 1, 0));
  can[n][m] = 1;
  for (std::size_t i = n + 1; i-- > 0;) {
    for (std::size_t j = m + 1; j-- > 0;) {
      if (i == n && j == m) continue;
      bool r = false;
      if (i < n && a[i] == kDoubleWild) {
        // '**' matches zero levels, or eats one more level of b.
        r = can[i + 1][j] || (j < m && can[i][j + 1]);
      } else if (j < m && b[j] == kDoubleWild) {
        r = can[i][j + 1] || (i < n && can[i + 1][j]);
      } else if (i < n && j < m) {
        const bool chunk_ok = a[i] == kSingleWild || b[j] == kSingleWild || a[i] == b[j];
        r = chunk_ok && can[i + 1][j + 1];
      }
      can[i][j] = r ? 1 : 0;
    }
  }
  return can[0][0] != 0;
}

// Inclusion: every key of b is a key of a. Level-by-level alignment is not enough (b = "**/x/x"
// is included in a = "*/*/**" although b's "**" faces a's "*"), so this walks b's levels while
// tracking every position a can be in: a product of b with the subset construction of a.
// A '*' of b is replaced by a fresh chunk that no literal of a equals (the worst case), a '**' of
// b by any number of such chunks. b is included iff every way through b ends with a at its end.
bool IncludeLevels(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  const std::size_t n = a.size();
  const std::size_t m = b.size();
  using States = std::vector<bool>;  // positions 0..n of a
  auto close = [&](States s) {       // a's '**' may match no level
    for (std::size_t i = 0; i < n; ++i) {
      if (s[i] && a[i] == kDoubleWild) s[i + 1] = true;
    }
    return s;
  };
  // chunk == nullptr: a fresh chunk, equal to no literal of a.
  auto step = [&](const States& s, const std::string* chunk) {
    States next(n + 1, false);
    for (std::size_t i = 0; i < n; ++i) {
      if (!s[i]) continue;
      if (a[i] == kDoubleWild) {
        next[i] = true;
      } else if (a[i] == kSingleWild || (chunk != nullptr && a[i] == *chunk)) {
        next[i + 1] = true;
      }
    }
    return close(std::move(next));
  };

  // A walk state: position in b, the positions a can be in, and whether a level was consumed
  // (a key has at least one level, so "**" denotes no empty key).
  struct Walk {
    std::size_t j;
    States s;
    bool nonempty;
    bool operator==(const Walk& o) const { return j == o.j && nonempty == o.nonempty && s == o.s; }
  };
  States start(n + 1, false);
  start[0] = true;
  std::vector<Walk> todo = {{0, close(std::move(start)), false}};
  std::vector<Walk> seen;
  while (!todo.empty()) {
    Walk w = std::move(todo.back());
    todo.pop_back();
    if (std::find(seen.begin(), seen.end(), w) != seen.end()) continue;
    seen.push_back(w);
    if (w.j == m) {
      if (w.nonempty && !w.s[n]) return false;  // a key of b that a does not match
      continue;
    }
    if (b[w.j] == kDoubleWild) {
      todo.push_back({w.j + 1, w.s, w.nonempty});       // b's '**' as no level
      todo.push_back({w.j, step(w.s, nullptr), true});  // ... or one more fresh level
    } else if (b[w.j] == kSingleWild) {
      todo.push_back({w.j + 1, step(w.s, nullptr), true});
    } else {
      todo.push_back({w.j + 1, step(w.s, &b[w.j]), true});
    }
  }
  return true;
}

}  // namespace

StatusOr<KeyExpr> KeyExpr::Parse(std::string_view text) {
  const std::string quoted = "invalid key expression '" + std::string(text) + "': ";
  if (text.empty()) {
    return InvalidArgumentError(quoted +
                                "it is empty; write levels separated by '/', e.g. "
                                "parasim/srv1/*/state");
  }
  if (text.size() > kMaxLength) {
    return InvalidArgumentError(quoted + "it is " + std::to_string(text.size()) +
                                " characters long, at most " + std::to_string(kMaxLength) +
                                " are allowed");
  }

  KeyExpr out;
  out.text_ = std::string(text);
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = text.find('/', start);
    const std::string_view level = text.substr(
        start, slash == std::string_view::npos ? std::string_view::npos : slash - start);
    const std::size_t number = out.levels_.size() + 1;
    const std::string where = "level " + std::to_string(number);
    if (level.empty()) {
      std::string why = start == 0                        ? "a leading '/'"
                        : slash == std::string_view::npos ? "a trailing '/'"
                                                          : "'//'";
      return InvalidArgumentError(quoted + where + " is empty (" + why +
                                  "); levels are separated by a single '/' and are never empty");
    }
    if (level != kSingleWild && level != kDoubleWild) {
      const std::string problem = ChunkProblem(level);
      if (!problem.empty()) {
        return InvalidArgumentError(quoted + where + " '" + std::string(level) + "' " + problem);
      }
    } else {
      out.concrete_ = false;
    }
    if (!out.levels_.empty() && out.levels_.back() == kDoubleWild) {
      if (level == kDoubleWild) {
        return InvalidArgumentError(quoted + "levels " + std::to_string(number - 1) + " and " +
                                    std::to_string(number) +
                                    " are '**/**', which is not in canon form: write a single "
                                    "'**'");
      }
      if (level == kSingleWild) {
        return InvalidArgumentError(quoted + "levels " + std::to_string(number - 1) + " and " +
                                    std::to_string(number) +
                                    " are '**/*', which is not in canon form: write '*/**'");
      }
    }
    out.levels_.emplace_back(level);
    if (slash == std::string_view::npos) break;
    start = slash + 1;
  }
  return out;
}

KeyExpr::KeyExpr(std::string_view text) {
  StatusOr<KeyExpr> parsed = Parse(text);
  if (!parsed.ok()) throw std::invalid_argument(parsed.status().message());
  *this = std::move(parsed).value();
}

Status ValidateChunk(std::string_view chunk, std::string_view what) {
  // Identifiers are also file names (recordings, missions): the common rule, stricter than a
  // key-expression level (no leading '.', so never "." or "..").
  return ValidateIdentifier(chunk, what);
}

bool Intersects(const KeyExpr& a, const KeyExpr& b) {
  return IntersectLevels(a.levels(), b.levels());
}

bool Includes(const KeyExpr& a, const KeyExpr& b) { return IncludeLevels(a.levels(), b.levels()); }

bool Matches(const KeyExpr& pattern, const KeyExpr& key) {
  if (!key.IsConcrete()) {
    throw std::invalid_argument("Matches: '" + key.str() +
                                "' has a wildcard, it is a pattern and not a key; use Intersects "
                                "or Includes to compare two patterns");
  }
  // For a concrete key, inclusion and intersection coincide; the intersection table is cheaper.
  return IntersectLevels(pattern.levels(), key.levels());
}

bool MatchesLevels(const KeyExpr& pattern, const std::string_view* key, std::size_t count) {
  // The set of key positions the pattern's levels so far can end at, as bits: no allocation, for
  // per-sample filters. Keys longer than 63 levels cannot exist (255 characters at most).
  if (count == 0 || count > 63) return false;
  const std::uint64_t all = count == 63 ? ~std::uint64_t{0} : (std::uint64_t{1} << (count + 1)) - 1;
  std::uint64_t at = 1;  // position 0
  for (const std::string& level : pattern.levels()) {
    if (level == kDoubleWild) {
      // Any number of levels: every position from the lowest reached on.
      at = at == 0 ? 0 : all & ~((at & (~at + 1)) - 1);
    } else if (level == kSingleWild) {
      at = (at << 1) & all;
    } else {
      std::uint64_t next = 0;
      for (std::size_t j = 0; j < count; ++j) {
        if ((at >> j & 1) != 0 && key[j] == level) next |= std::uint64_t{1} << (j + 1);
      }
      at = next;
    }
    if (at == 0) return false;
  }
  return (at >> count & 1) != 0;
}

bool MatchesSessionKey(const KeyExpr& pattern, std::string_view server_id,
                       std::string_view session_id, std::string_view stream) {
  if (!IsIdentifier(server_id) || !IsIdentifier(session_id)) return false;
  const std::string_view levels[] = {kKeyRoot, server_id, session_id, stream};
  return MatchesLevels(pattern, levels, 4);
}

bool MatchesServerKey(const KeyExpr& pattern, std::string_view server_id, std::string_view stream) {
  if (!IsIdentifier(server_id)) return false;
  const std::string_view levels[] = {kKeyRoot, server_id, stream};
  return MatchesLevels(pattern, levels, 3);
}

std::string WriterPartition(const KeyExpr& key) {
  if (!key.IsConcrete()) {
    throw std::invalid_argument("WriterPartition: '" + key.str() +
                                "' has a wildcard; a writer publishes on a concrete key");
  }
  if (key.size() < 3) {
    throw std::invalid_argument("WriterPartition: '" + key.str() +
                                "' has fewer than 3 levels; a publishable key is "
                                "<root>/<server>/<stream> or <root>/<server>/<session>/<stream>, "
                                "e.g. parasim/srv1/s42/state");
  }
  return key.levels()[0] + "/" + key.levels()[1];
}

std::vector<std::string> ReaderPartitions(const KeyExpr& pattern) {
  const std::vector<std::string>& levels = pattern.levels();
  const bool any_double =
      std::find(levels.begin(), levels.end(), std::string(kDoubleWild)) != levels.end();
  // Without '**' the pattern matches keys of exactly its own length only.
  if (!any_double && levels.size() < 3) return {};
  // A leading '**' may stand for the root and the server level, or for none of them.
  if (levels[0] == kDoubleWild) return {"*"};
  // The first level is the root (a chunk or '*', as fnmatch writes it too). The second is the
  // server's, unless it is '**', which may stand for any number of levels.
  if (levels[1] == kDoubleWild) return {levels[0] + "/*"};
  return {levels[0] + "/" + levels[1]};
}

StatusOr<KeyExpr> SessionKey(std::string_view server_id, std::string_view session_id,
                             std::string_view stream) {
  if (Status s = ValidateChunk(server_id, "server id"); !s.ok()) return s;
  if (Status s = ValidateChunk(session_id, "session id"); !s.ok()) return s;
  if (Status s = ValidateChunk(stream, "stream name"); !s.ok()) return s;
  std::string text;
  text.reserve(kKeyRoot.size() + server_id.size() + session_id.size() + stream.size() + 3);
  text.append(kKeyRoot).append("/").append(server_id).append("/").append(session_id);
  text.append("/").append(stream);
  return KeyExpr::Parse(text);
}

StatusOr<KeyExpr> ServerKey(std::string_view server_id, std::string_view stream) {
  if (Status s = ValidateChunk(server_id, "server id"); !s.ok()) return s;
  if (Status s = ValidateChunk(stream, "stream name"); !s.ok()) return s;
  std::string text;
  text.append(kKeyRoot).append("/").append(server_id).append("/").append(stream);
  return KeyExpr::Parse(text);
}

}  // namespace parasim
