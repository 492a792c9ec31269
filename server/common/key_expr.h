// Zenoh-style key expressions and their mapping onto DDS partitions.
//
// Pure C++: no DDS here; the session layer, the transport and the clients share it.
//
// Grammar (a subset of Zenoh's key-expression language, docs/transport.md):
//   key_expr := level ( '/' level )*
//   level    := chunk | '*' | '**'
//   chunk    := [A-Za-z0-9_.-]{1,64}
// - Levels are separated by exactly one '/': no leading or trailing '/', no empty level.
// - '*' matches exactly one level; '**' matches any number of levels, zero included. Both are
//   whole levels only ("a*" or "*a" are rejected).
// - Canon form as Zenoh requires it: "**/**" is rejected (write "**") and "**/*" is rejected
//   (write "*/**"), so that two different strings never denote the same set of keys.
// - At most 255 characters in all.
// Deliberately not supported: Zenoh's sub-chunk wildcard "$*" and verbatim chunks ("@..."); the
// characters '$', '@', '?', '#', '[', ']', '\\' and whitespace are rejected, which also keeps every
// key free of the characters fnmatch treats specially.
//
// A key is a key expression without wildcards (IsConcrete()).
//
// DDS mapping (docs/transport.md): every stream of a server lives in one partition, the key's
// first two levels "parasim/<server>" (WriterPartition), on the topic named after the last level
// (the stream); sessions are instances of that topic, not partitions. Fast DDS matches partitions
// with fnmatch(3) without FNM_PATHNAME, so a reader asks for ReaderPartitions(pattern), which
// accepts at least the partition of every key the pattern matches, and then filters each sample
// exactly (MatchesSessionKey, writer-side where a content filter can do it).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"

namespace parasim {

class KeyExpr {
 public:
  static constexpr std::size_t kMaxLength = 255;
  static constexpr std::size_t kMaxChunkLength = 64;

  /// Parses and validates `text`. The error (INVALID_ARGUMENT) quotes the expression, says which
  /// level is wrong and what is allowed.
  static StatusOr<KeyExpr> Parse(std::string_view text);

  /// As Parse, but throws std::invalid_argument with the same message; for expressions built
  /// from constants and already-validated identifiers.
  explicit KeyExpr(std::string_view text);

  const std::string& str() const { return text_; }
  const std::vector<std::string>& levels() const { return levels_; }
  std::size_t size() const { return levels_.size(); }
  /// True if no level is '*' or '**'.
  bool IsConcrete() const { return concrete_; }

  friend bool operator==(const KeyExpr& a, const KeyExpr& b) { return a.text_ == b.text_; }
  friend bool operator!=(const KeyExpr& a, const KeyExpr& b) { return !(a == b); }

 private:
  KeyExpr() = default;

  std::string text_;
  std::vector<std::string> levels_;
  bool concrete_ = true;
};

/// Checks that `chunk` is an identifier (a server, session, client or request id, a mission
/// name): common/identifier.h's rule, which also makes it a safe file-name component. The error
/// names `what` ("session id") and the rule.
Status ValidateChunk(std::string_view chunk, std::string_view what);

/// True if at least one key belongs to both sets (Zenoh's intersection, symmetric).
bool Intersects(const KeyExpr& a, const KeyExpr& b);

/// True if every key of `b` also belongs to `a` (Zenoh's inclusion).
bool Includes(const KeyExpr& a, const KeyExpr& b);

/// True if the concrete `key` belongs to `pattern`. Throws std::invalid_argument if `key` has a
/// wildcard (that is a pattern, use Intersects or Includes).
bool Matches(const KeyExpr& pattern, const KeyExpr& key);

/// Matches(pattern, key) for the concrete key made of `levels[0, count)`, without building a
/// KeyExpr and without allocating: for per-sample filters. The levels are taken as they are (the
/// caller checks they are chunks).
bool MatchesLevels(const KeyExpr& pattern, const std::string_view* levels, std::size_t count);

/// Matches(pattern, SessionKey(server_id, session_id, stream)) without allocating; false if an id
/// is not an identifier (such a sample has no key).
bool MatchesSessionKey(const KeyExpr& pattern, std::string_view server_id,
                       std::string_view session_id, std::string_view stream);
/// Matches(pattern, ServerKey(server_id, stream)) without allocating; false for a bad id.
bool MatchesServerKey(const KeyExpr& pattern, std::string_view server_id, std::string_view stream);

/// The DDS partition of a writer publishing on the concrete `key`: its first two levels, the
/// root and the server, e.g. "parasim/srv1" for "parasim/srv1/s42/state" and for
/// "parasim/srv1/command". One partition per server: a server's sessions are instances of its
/// stream writers, so that one writer carries the samples of every session (docs/transport.md).
/// Throws std::invalid_argument if `key` has a wildcard or fewer than three levels.
std::string WriterPartition(const KeyExpr& key);

/// The fnmatch partition patterns a reader of `pattern` must ask for: for every key K of at least
/// three levels with Matches(pattern, K), fnmatch(p, WriterPartition(K), 0) == 0 for at least one
/// returned p. The pattern's first two levels as they are when neither is '**' ("parasim/srv1",
/// "parasim/*"); "<first>/*" when the second is '**'; "*" when the first is. The result may
/// accept more, so the reader filters samples exactly. An empty result means that no publishable
/// key can match: create no reader (an empty partition list would be DDS' default partition).
std::vector<std::string> ReaderPartitions(const KeyExpr& pattern);

/// Stream names: the last level of a session's keys, parasim/<server>/<session>/<stream>.
inline constexpr std::string_view kStateStream = "state";
inline constexpr std::string_view kEventsStream = "events";
inline constexpr std::string_view kInfoStream = "info";
/// Server-level streams: parasim/<server>/<stream>.
inline constexpr std::string_view kServerInfoStream = "server";
inline constexpr std::string_view kHealthStream = "health";
inline constexpr std::string_view kCommandStream = "command";
inline constexpr std::string_view kReplyStream = "reply";

/// The root level of every parasim key.
inline constexpr std::string_view kKeyRoot = "parasim";

/// "parasim/<server_id>/<session_id>/<stream>"; INVALID_ARGUMENT if an id is not a valid chunk.
/// This is how a reader rebuilds the key of a received sample from its key fields.
StatusOr<KeyExpr> SessionKey(std::string_view server_id, std::string_view session_id,
                             std::string_view stream);

/// "parasim/<server_id>/<stream>"; INVALID_ARGUMENT if server_id is not a valid chunk.
StatusOr<KeyExpr> ServerKey(std::string_view server_id, std::string_view stream);

}  // namespace parasim
