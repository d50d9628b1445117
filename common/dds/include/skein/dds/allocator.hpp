#pragma once
// Heap policy of the DDS processes (skein-agent, skein-ground).

namespace skein::dds {

// Keeps freed heap memory in the process instead of handing it back to the kernel at once: a
// lockstep step frees and allocates the same few hundred kB again, and glibc's default trim and
// mmap thresholds would fault those pages in anew every step (docs/design.md, architecture).
// Call once, first thing in main(). False if glibc refused a setting (the caller warns).
bool keepFreedHeapMemory();

}  // namespace skein::dds
