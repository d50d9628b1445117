#pragma once
// The error of a scenario that does not load: its message names the file, the key and the value.
#include <stdexcept>

namespace skein {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace skein
