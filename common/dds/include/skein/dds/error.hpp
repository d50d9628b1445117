#pragma once
// The one exception type of the DDS glue: a bad profile file, a missing deploy file, an entity
// Fast DDS would not create. Its message names the file, profile or option.
#include <stdexcept>

namespace skein::dds {

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace skein::dds
