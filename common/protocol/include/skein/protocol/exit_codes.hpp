#pragma once
// Every program's exit codes, in one place: scripts, skein-sweep and the tests read them. The
// shared ones first; 3 and 4 mean different things to skein-agent and skein-sweep, so theirs
// carry the program's name.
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

// skein-agent.
inline constexpr int kExitAgentStopped = 3;     // the ground station stopped the run before its end
inline constexpr int kExitAgentGroundLost = 4;  // the ground station was lost (silence or liveliness)

// skein-sweep.
inline constexpr int kExitSweepUnsafe = 3;     // --require-safe: some run had a collision or incursion
inline constexpr int kExitSweepNotFormed = 4;  // --require-formed: too few runs formed in time
// --require-safe-feasible: a run whose start (and every map change) passed the start-feasibility
// test had a collision or incursion.
inline constexpr int kExitSweepUnsafeFeasible = 8;
inline constexpr int kExitInterrupted = 130;   // SIGINT/SIGTERM (skein-sweep: finished runs written)

}  // namespace skein
