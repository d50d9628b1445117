#include "skein/controller/priority.hpp"

namespace skein {

bool outranks(const PriorityKey& a, const PriorityKey& b) {
  if (a.obstacle_active != b.obstacle_active) return a.obstacle_active;
  if (a.distance_error_m != b.distance_error_m) return a.distance_error_m < b.distance_error_m;
  return a.id < b.id;
}

}  // namespace skein
