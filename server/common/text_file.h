// Reading a user's input file (a mission, a table, a time history) whole, safely: only a regular
// file is read (a folder, a FIFO, a device such as /dev/zero or a terminal behind /dev/stdin is
// refused before any byte is read, so an endless source cannot hang or exhaust memory), and only up
// to a stated size. Every refusal is a parasim::InputError naming the file and what is allowed.
#pragma once

#include <cstddef>
#include <string>

namespace parasim {

/// Largest mission file read (16 MiB: the reference mission is 6 KiB).
constexpr std::size_t kMaxMissionFileBytes = std::size_t{16} << 20;
/// Largest table file read (64 MiB: a 1-degree aerodynamic table is 30 KiB).
constexpr std::size_t kMaxTableFileBytes = std::size_t{64} << 20;
/// Largest time history read back (`parasim spectrum`, replays; 1 GiB: the ARD mission's at
/// 100 Hz is 38-56 MB).
constexpr std::size_t kMaxTimeHistoryFileBytes = std::size_t{1} << 30;

/// The whole content of the regular file at path, at most max_bytes long. `what` names the kind
/// of file in messages ("mission file", "table"). Throws InputError otherwise.
std::string ReadRegularTextFile(const std::string& path, std::size_t max_bytes,
                                const std::string& what);

/// What a path that is not a regular file is ("a folder", "a FIFO (named pipe)", "a character
/// device", ...), or "" for a regular file or a path that does not exist.
std::string DescribeSpecialFile(const std::string& path);

/// s shown in a message: at most max_chars characters, bytes outside printable ASCII as \xNN,
/// "..." when cut (a file's content echoed back must not flood or garble a terminal).
std::string Excerpt(const std::string& s, std::size_t max_chars = 40);

/// 1-based line and column of the first NUL byte or of a tab in a line's indentation (YAML
/// indents with spaces only), line 0 if none; kind says which ("NUL byte", "tab").
struct TextFault {
  int line = 0;
  int column = 0;
  std::string kind;
};
TextFault FindNulByte(const std::string& text);
TextFault FindIndentationTab(const std::string& text);

}  // namespace parasim
