#include "skein/dds/allocator.hpp"

#include <malloc.h>

namespace skein::dds {

bool keepFreedHeapMemory() {
  // Setting any of these ends glibc's dynamic thresholds, so the mmap threshold is set too: to
  // glibc's largest (32 MB on 64-bit, HEAP_MAX_SIZE / 2; a larger value is refused, as is this
  // one when glibc.malloc.hugetlb shrinks the heaps).
  const bool trim = mallopt(M_TRIM_THRESHOLD, 64 << 20) == 1;
  const bool mmap = mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
  const bool pad = mallopt(M_TOP_PAD, 16 << 20) == 1;
  return trim && mmap && pad;
}

}  // namespace skein::dds
