#pragma once
// The priority rule of (3.6), (3.8) as docs/paper.md reads it.
namespace skein {

struct PriorityKey {
  bool obstacle_active = false;
  double distance_error_m = 0;
  int id = 0;
};

// True when a outranks b: obstacle mode first, then the smaller distance error, then the lower id.
bool outranks(const PriorityKey& a, const PriorityKey& b);

}  // namespace skein
