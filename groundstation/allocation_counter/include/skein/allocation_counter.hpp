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

}  // namespace skein
