// The DDS processes' heap policy (keepFreedHeapMemory): a block freed and allocated again, as
// a lockstep step does with its relayed plans, is not faulted in afresh each time. mallopt is
// process-wide, so each measurement runs in a child of its own.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "skein/dds/allocator.hpp"

namespace {

// Minor page faults of 200 rounds of a lockstep step's heap traffic in miniature (100 blocks of
// 5 kB, the relayed plans and their payloads, and one of 300 kB, allocated, touched and freed
// together), in a child of its own; -1 if it failed.
long faultsOfReallocation(bool keep) {
  int fd[2];
  if (pipe(fd) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    if (keep) skein::dds::keepFreedHeapMemory();
    rusage before{}, after{};
    getrusage(RUSAGE_SELF, &before);
    for (int round = 0; round < 200; ++round) {
      char* blocks[100];
      for (char*& b : blocks) {
        b = static_cast<char*>(std::malloc(5000));
        if (!b) _exit(3);
        std::memset(b, round, 5000);
      }
      auto* big = static_cast<char*>(std::malloc(300000));
      if (!big) _exit(3);
      std::memset(big, round, 300000);
      asm volatile("" : : "r"(big), "r"(blocks) : "memory");
      for (char* b : blocks) std::free(b);
      std::free(big);
    }
    getrusage(RUSAGE_SELF, &after);
    const long faults = after.ru_minflt - before.ru_minflt;
    const bool ok = write(fd[1], &faults, sizeof faults) == static_cast<ssize_t>(sizeof faults);
    _exit(ok ? 0 : 4);
  }
  close(fd[1]);
  long faults = -1;
  if (read(fd[0], &faults, sizeof faults) != static_cast<ssize_t>(sizeof faults)) faults = -1;
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? faults : -1;
}

TEST(DdsAllocator, FreedBlocksAreReusedWithoutFaultingTheirPagesInAgain) {
  const long plain = faultsOfReallocation(false), kept = faultsOfReallocation(true);
  ASSERT_GE(plain, 0);
  ASSERT_GE(kept, 0);
  // Measured here: plain glibc ~33 000 faults (the freed heap top trimmed and faulted in again
  // every round), with the policy ~200 (the first round's pages).
  EXPECT_LT(kept * 10, plain) << "plain glibc " << plain << " faults, with the policy " << kept;
  std::printf("faults: plain glibc %ld, with the policy %ld\n", plain, kept);
}

}  // namespace
