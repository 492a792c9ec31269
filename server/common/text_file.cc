#include "common/text_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/error.h"

namespace parasim {
namespace {

std::string KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string MiB(std::size_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

/// Closes the descriptor on every path out.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string DescribeSpecialFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return "";
  return KindOf(st.st_mode);
}

std::string ReadRegularTextFile(const std::string& path, std::size_t max_bytes,
                                const std::string& what) {
  const auto fail = [&](const std::string& why) {
    throw InputError(FormatInputError(path, 0, "", why));
  };
  // O_NONBLOCK: opening a FIFO without a writer must not wait; the type is checked on the open
  // descriptor (no window between a check and the open), before anything is read.
  Fd file;
  file.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (file.fd < 0) {
    fail("cannot open the file for reading: " + std::string(std::strerror(errno)));
  }
  struct stat st {};
  if (::fstat(file.fd, &st) != 0) fail("cannot read the " + what + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) {
    fail("is " + KindOf(st.st_mode) + "; the " + what +
         " must be a regular file (folders, pipes, devices and sockets are not read)");
  }
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    fail("the " + what + " is " + std::to_string(st.st_size) + " bytes; at most " + MiB(max_bytes) +
         " is read");
  }
  const int flags = ::fcntl(file.fd, F_GETFL);
  if (flags >= 0) ::fcntl(file.fd, F_SETFL, flags & ~O_NONBLOCK);
  // Read to the end, but never past the limit: a file that grows while it is read (or a
  // /proc-like file that reports size 0) is still bounded.
  std::string text;
  char buffer[65536];
  while (true) {
    const ssize_t n = ::read(file.fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot read the " + what + ": " + std::strerror(errno));
    }
    if (n == 0) break;
    if (text.size() + static_cast<std::size_t>(n) > max_bytes) {
      fail("the " + what + " is longer than " + MiB(max_bytes) + "; at most that is read");
    }
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

std::string Excerpt(const std::string& s, std::size_t max_chars) {
  std::string out;
  std::size_t shown = 0;
  for (const char c : s) {
    if (shown == max_chars) return out + "...";
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", u);
      out += hex;
    }
    ++shown;
  }
  return out;
}

TextFault FindNulByte(const std::string& text) {
  const std::size_t at = text.find('\0');
  if (at == std::string::npos) return {};
  int line = 1;
  std::size_t line_start = 0;
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++line;
      line_start = i + 1;
    }
  }
  return {line, static_cast<int>(at - line_start) + 1, "NUL byte"};
}

TextFault FindIndentationTab(const std::string& text) {
  int line = 0;
  for (std::size_t start = 0; start < text.size();) {
    ++line;
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    // The indentation: spaces, tabs and the dashes of list entries ("  - - x").
    std::size_t first = start;
    while (first < end && (text[first] == ' ' || text[first] == '\t' || text[first] == '-')) {
      ++first;
    }
    // Blank and comment-only lines carry no structure.
    const bool content = first < end && text[first] != '#' && text[first] != '\r';
    if (content) {
      const std::size_t tab = text.find('\t', start);
      if (tab < first) return {line, static_cast<int>(tab - start) + 1, "tab"};
    }
    start = end + 1;
  }
  return {};
}

}  // namespace parasim
