#pragma once
// The exit codes the programs share (scripts, skein-sweep and the tests read them). A program
// with more outcomes numbers them from 3 up itself.
namespace skein {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;  // the run or the requested work failed
inline constexpr int kExitBadInput = 2;   // a bad command line, input file or option value
// Refused: the identity asked for is already taken (skein-ground: another ground station holds
// the run id; skein-agent: another participant flies the UAV id in the run).
inline constexpr int kExitIdentityTaken = 5;

}  // namespace skein
