#pragma once
// Counts heap allocations (malloc, calloc, realloc, and so operator new) made by this process
// while counting is on. Linking skein_allocation_counter interposes those functions for the
// whole executable, so only benchmarks and tests link it, never the flight programs.
namespace skein {

class AllocationCount {
 public:
  AllocationCount();   // starts counting from zero
  ~AllocationCount();  // stops
  long count() const;  // allocations so far
  AllocationCount(const AllocationCount&) = delete;
  AllocationCount& operator=(const AllocationCount&) = delete;
};

// The plan exchange of a lockstep step as InProcessSimulation runs it (every UAV's plan to every
// other), with the allocations of each delivery passed to `counted(n)`.
template <typename Uavs, typename OnDelivery>
void exchangePlansCounting(Uavs& uavs, OnDelivery counted) {
  for (auto& sender : uavs)
    for (auto& receiver : uavs) {
      if (receiver == sender) continue;
      const AllocationCount count;
      receiver->receivePlan(sender->plan());
      counted(count.count());
    }
}

}  // namespace skein
