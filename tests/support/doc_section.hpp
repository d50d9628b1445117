#pragma once
// The text of README.md between two marker lines (the tables generated from the code's lists).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace skein::test {

// What lies between "<!-- NAME: begin -->\n" and "<!-- NAME: end -->"; a failure and "" if the
// markers are not there.
inline std::string readmeSection(const std::string& name) {
  std::ifstream in(std::string(SKEIN_SOURCE_DIR) + "/README.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string readme = text.str();
  const std::string begin = "<!-- " + name + ": begin -->\n";
  const std::string end = "<!-- " + name + ": end -->";
  const std::size_t b = readme.find(begin), e = readme.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b) {
    ADD_FAILURE() << "README.md has no markers '" << begin << "' ... '" << end << "'";
    return "";
  }
  return readme.substr(b + begin.size(), e - b - begin.size());
}

}  // namespace skein::test
