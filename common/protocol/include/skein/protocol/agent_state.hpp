#pragma once
// The states an agent reports in its status (msg::AgentState): what the agent sets and what the
// ground station and the other agents read.
namespace skein {

enum class AgentState { kWaitingMission, kPreparing, kReady, kRunning, kDone, kFailed };

// "matching its peers", ... (the ground station's words for an agent's state).
inline const char* agentStateName(AgentState s) {
  switch (s) {
    case AgentState::kWaitingMission: return "waiting for the mission";
    case AgentState::kPreparing: return "matching its peers";
    case AgentState::kReady: return "ready";
    case AgentState::kRunning: return "running";
    case AgentState::kDone: return "done";
    case AgentState::kFailed: return "failed";
  }
  return "?";
}

}  // namespace skein
