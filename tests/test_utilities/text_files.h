// Reading back what the code under test wrote: a whole file, its lines, a CSV row's cells.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace parasim::test {

/// The file's bytes; empty if it cannot be read (the test's expectations then say what is
/// missing).
inline std::string ReadFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The lines of `text`, without their ends of line.
inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) lines.push_back(line);
  return lines;
}

/// The cells of one CSV row (no quoting: the rows of parasim's own tables).
inline std::vector<std::string> Split(const std::string& row) {
  std::vector<std::string> cells;
  std::stringstream s(row);
  for (std::string cell; std::getline(s, cell, ',');) cells.push_back(cell);
  return cells;
}

}  // namespace parasim::test
