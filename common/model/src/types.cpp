#include "skein/model/types.hpp"

#include <cmath>

namespace skein {

double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * kPi);  // in [-pi, pi]
  return a <= -kPi ? a + 2.0 * kPi : a;
}

}  // namespace skein
