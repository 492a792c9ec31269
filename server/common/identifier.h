// The one rule for the server's identifiers: server ids, session ids, client and request ids,
// mission names. An identifier is a key-expression level (parasim/<server>/<session>/...) and,
// for sessions and missions, also a file-name component (<data_dir>/<session_id>/...,
// <missions_dir>/<name>.yaml), so the rule is the intersection of what both allow:
//
//   identifier := [A-Za-z0-9_-] [A-Za-z0-9_.-]{0,63}     (1 to 64 characters)
//
// - Only those 65 ASCII characters: no '/' or '\\' (a path separator on one system or another),
//   no NUL (it ends a C path early), no whitespace or control characters, no non-ASCII byte
//   (UTF-8 sequences could normalise differently on different file systems).
// - Not starting with '.': this refuses ".", ".." and "..." (a dot-only component names the
//   folder itself or its parent, and "..." is a valid but confusing name), and every hidden name
//   (".cache", ".ssh"): a hidden recording folder is easily missed by `ls` and by backups that
//   skip dot files, and a hidden name is how configuration folders of other programs are spelt.
//   A '.' inside or at the end ("run.1", "v2.") is harmless on POSIX file systems and stays.
// - A leading '-' is allowed: it has no meaning to the file system, and existing client ids are
//   made of a program name, host and pid joined by '-'.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "common/status.h"

namespace parasim {

inline constexpr std::size_t kMaxIdentifierLength = 64;

/// The allowed form, for messages: "1 to 64 characters from [A-Za-z0-9_.-], not starting with '.'".
extern const char* const kIdentifierRule;

/// OK, or INVALID_ARGUMENT "invalid <what> '<id>': <why>; allowed: <rule>". `what` names the
/// field ("session id"). The id is shown with bytes outside printable ASCII as \xNN, so that a
/// hostile id cannot garble a log or a terminal.
Status ValidateIdentifier(std::string_view id, std::string_view what);

/// True if ValidateIdentifier(id, ...) is OK.
bool IsIdentifier(std::string_view id);

/// `text` with bytes outside printable ASCII as \xNN and at most max_chars characters ("..."
/// when cut): for echoing untrusted text in messages.
std::string PrintableExcerpt(std::string_view text, std::size_t max_chars = 80);

}  // namespace parasim
