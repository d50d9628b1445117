#pragma once
// Heap policy of the DDS processes (skein-agent, skein-ground).

namespace skein::dds {

// Keeps freed heap memory in the process instead of handing it back to the kernel at once.
// glibc trims its heap top whenever more than 128 kB lie free there, and serves blocks from
// 128 kB up by mmap, unmapped again on free (its dynamic threshold aside). A lockstep step
// frees and allocates again the same few hundred kB (a tick's 100 relayed plans, its DDS
// payloads), so every step gave pages back and faulted them in zeroed again: at 100 agents on
// 2 cores half the CPU of a run went to page faults (perf: clear_page, set_pte, unmap). A trim
// threshold of 64 MB, an mmap threshold of 32 MB and a top pad of 16 MB end that; the resident size of an agent
// is what it was (23.9 MB at 100 agents), since the same memory is reused step after step.
// Call once, first thing in main(). False if glibc refused a setting (the caller warns).
bool keepFreedHeapMemory();

}  // namespace skein::dds
