#pragma once
// The text of a documentation file between two marker lines (the tables generated from the
// code's lists).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace skein::test {

// What lies between "<!-- NAME: begin -->\n" and "<!-- NAME: end -->" in the file at
// `relative_path` under the source tree (e.g. "docs/scenarios.md"); a failure and "" if the
// markers are not there.
inline std::string docSection(const std::string& relative_path, const std::string& name) {
  std::ifstream in(std::string(SKEIN_SOURCE_DIR) + "/" + relative_path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const std::string begin = "<!-- " + name + ": begin -->\n";
  const std::string end = "<!-- " + name + ": end -->";
  const std::size_t b = doc.find(begin), e = doc.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b) {
    ADD_FAILURE() << relative_path << " has no markers '" << begin << "' ... '" << end << "'";
    return "";
  }
  return doc.substr(b + begin.size(), e - b - begin.size());
}

}  // namespace skein::test
