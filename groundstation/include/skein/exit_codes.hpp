#pragma once
// The exit codes the programs share (scripts, skein-sweep and the tests read them). A program
// with more outcomes numbers them from 3 up itself.
namespace skein {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;  // the run or the requested work failed
inline constexpr int kExitBadInput = 2;   // a bad command line, input file or option value

}  // namespace skein
