#pragma once
// The exit codes the programs share (scripts, skein-sweep and the tests read them). A program
// with more outcomes numbers them 3 and 4 itself (skein-sweep, skein-agent); the shared ones
// after that are taken by none of them.
namespace skein {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;  // the run or the requested work failed
inline constexpr int kExitBadInput = 2;   // a bad command line, input file or option value
// A result file (log.csv, summary.json, run_status.json) could not be written: the message
// names the file and the OS reason; the run was ended at once.
inline constexpr int kExitOutputFailed = 5;
// Refused: the identity asked for is already taken (skein-ground: another ground station holds
// the run id; skein-agent: another participant flies the UAV id in the run).
inline constexpr int kExitIdentityTaken = 6;
// skein-ground --resume DIR refused: DIR's run is complete or ended, its files do not parse, it
// is another --run-id's, or it cannot be resumed (--spawn, realtime); the message says which.
inline constexpr int kExitResumeRefused = 7;

}  // namespace skein
