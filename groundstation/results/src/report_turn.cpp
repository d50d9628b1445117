// The report's lines about the reference's sharpest turn: whether the roll saturates (and why
// not, from the turn's geometry) and whether the errors grow in it, then recover.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <vector>

#include "report_parts.hpp"

namespace skein::plots::report {

namespace {

// The turn whose roll the paper's sharp-turn claims are about: the largest |w_r|.
const TurnSegment* sharpestTurn(const RunData& d) {
  const TurnSegment* best = nullptr;
  for (const TurnSegment& s : d.turns)
    if (s.rate_radps != 0 && (!best || std::abs(s.rate_radps) > std::abs(best->rate_radps)))
      best = &s;
  return best;
}

bool rollAtBound(const LogRow& r, const InputBounds& b) {
  return std::abs(r.cmd_roll_rad) >= b.roll_max_rad - 0.05 * M_PI / 180.0;
}

// One UAV's commanded roll in the turn.
struct TurnRoll {
  double peak_deg = 0;  // largest |commanded roll|
  int saturated_rows = 0;
  double first_sat_t = 0;
};

struct TurnStats {
  std::map<int, TurnRoll> roll;  // every UAV of the log
  std::vector<int> saturating_ids;
  double max_error = 0, max_error_t = 0;
  int max_error_id = 0;
  double error_before = 0;  // worst error of any UAV in the 10 s before the turn
};

TurnStats turnStats(const RunData& d, double from, double to) {
  TurnStats s;
  for (const auto& [id, rows] : d.by_uav) {
    // The turn is group 0's reference's: another group's UAVs fly their own.
    if (d.other_group_ids.count(id) != 0) continue;
    TurnRoll& roll = s.roll[id];
    for (const LogRow& r : rows) {
      if (r.t_s > from && r.t_s <= to) {
        roll.peak_deg = std::max(roll.peak_deg, std::abs(r.cmd_roll_rad) * 180 / M_PI);
        if (rollAtBound(r, d.bounds)) {
          if (roll.saturated_rows == 0) roll.first_sat_t = r.t_s;
          ++roll.saturated_rows;
        }
      }
      // Errors: the turn and the 25 s after it, where the paper's errors peak and recover.
      if (r.t_s > from && r.t_s <= to + 25 && r.distance_error_m > s.max_error) {
        s.max_error = r.distance_error_m;
        s.max_error_t = r.t_s;
        s.max_error_id = id;
      }
      if (r.t_s > from - 10 && r.t_s <= from) s.error_before = std::max(s.error_before, r.distance_error_m);
    }
    if (roll.saturated_rows > 0) s.saturating_ids.push_back(id);
  }
  return s;
}

std::string idList(const std::vector<int>& ids) {
  std::string out;
  for (std::size_t i = 0; i < ids.size(); ++i) out += (i ? ", " : "") + std::to_string(ids[i]);
  return out;
}

std::string deg(double rad) { return fmt("%.1f", rad * 180 / M_PI) + "°"; }

// The UAVs `ids`, each with its time at the roll bound in the turn:
// "1 (8.0 s, first at t = 100.5 s), 2 (...)", or "none".
std::string saturatingList(const TurnStats& ts, const std::vector<int>& ids, double dt_s) {
  std::string out;
  for (int id : ids) {
    const TurnRoll& r = ts.roll.at(id);
    out += (out.empty() ? "" : ", ") + std::to_string(id) + " (" +
           fmt("%.1f", r.saturated_rows * dt_s) + " s, first at t = " +
           fmt("%.1f", r.first_sat_t) + " s)";
  }
  return out.empty() ? "none" : out;
}

// The paper's sharp-turn figure (Fig. 9) is of UAV 4: its claim is judged on UAV 4, or on the
// figure's UAV when the run has no UAV 4.
constexpr int kPaperTurnUav = 4;

// The reference point in a steady turn at w, heading 0 (so that a heading is one off psi_r).
ReferencePoint steadyTurn(const RunData& d, double w) {
  ReferencePoint ref;
  ref.speed_mps = d.reference ? d.reference->speed_mps : 0;
  ref.turn_rate_radps = w;
  return ref;
}

// How slot `id` moves while the reference turns steadily at w (slotMotion, reference.hpp): its
// speed |(v_r - w x) f + w y r|, its coordinated-turn roll atan(v w / g), and its heading off
// psi_r, the step its heading takes when the turn starts. Unset without the scenario's offsets.
std::optional<SlotMotion> slotInTurn(const RunData& d, int id, double w) {
  const auto it = d.offsets.find(id);
  if (!d.reference || it == d.offsets.end()) return std::nullopt;
  return slotMotion(steadyTurn(d, w), it->second, d.gravity_mps2);
}

// "500 m left of and 288 m behind the reference point".
std::string offsetWords(const FormationOffset& o) {
  std::vector<std::string> parts;
  if (o.right_m != 0)
    parts.push_back(fmt("%g", std::abs(o.right_m)) + " m " + (o.right_m > 0 ? "right" : "left") +
                    " of");
  if (o.forward_m != 0)
    parts.push_back(fmt("%g", std::abs(o.forward_m)) + " m " +
                    (o.forward_m > 0 ? "ahead of" : "behind"));
  if (parts.empty()) return "on the reference point";
  return join(parts, " and ") + " the reference point";
}

// The step of a slot's heading when the turn starts (off psi_r): "3.7° out of the turn".
std::string headingStepWords(const SlotMotion& m, double w) {
  const double step = m.heading_rad;
  if (step == 0) return "0°";
  return deg(std::abs(step)) + (step * w > 0 ? " into the turn" : " out of the turn");
}

// "on the inside of this left turn" (x^dr on the side the turn goes).
std::string sideWords(const FormationOffset& o, double w) {
  const std::string turn = std::string(w < 0 ? "left" : "right") + " turn";
  if (o.right_m == 0) return "on the reference point's track in this " + turn;
  return std::string(w * o.right_m > 0 ? "on the inside" : "on the outside") + " of this " + turn;
}

// Why the paper's UAV does not saturate, from the turn's geometry (every number from the run's
// scenario): the roll its slot needs in the steady turn, the most any slot needs, the speed above
// which a slot would need the bound, the heading step of each slot when the turn starts (slots
// ahead of the reference point step into the turn), and the mirrored turn.
std::string notReproducedWhy(const RunData& d, const TurnStats& ts, int id, double w) {
  const std::optional<SlotMotion> slot = slotInTurn(d, id, w);
  const std::string uav = "UAV " + std::to_string(id);
  if (!slot) return uav + "'s slot is not in the scenario: the roll it needs cannot be computed.";
  const FormationOffset& o = d.offsets.at(id);
  const double bound = d.bounds.roll_max_rad;
  const std::string bound_deg = fmt("%g", bound * 180 / M_PI) + "°";
  std::ostringstream os;
  os << uav << "'s slot (" << offsetWords(o) << ") is " << sideWords(o, w)
     << ": it flies at |(v_r − w_r·x)f + w_r·y·r| = " << fmt("%.1f", slot->speed_mps)
     << " m/s and needs atan(v·w_r / g) = " << deg(std::abs(slot->roll_rad))
     << " of roll in the steady turn";
  if (std::abs(slot->roll_rad) >= bound) {
    os << ", at or beyond the " << bound_deg << " bound, yet its command peaks at "
       << fmt("%.1f", ts.roll.at(id).peak_deg) << "°.";
    return os.str();
  }
  const SlotMotion at_ref = slotMotion(steadyTurn(d, w), FormationOffset{}, d.gravity_mps2);
  double most = 0;
  int most_id = 0;
  for (const auto& [other, offset] : d.offsets) {
    const double r = std::abs(slotInTurn(d, other, w)->roll_rad);
    if (r > most) most = r, most_id = other;
  }
  os << ", below the " << bound_deg << " bound (the reference point needs "
     << deg(std::abs(at_ref.roll_rad)) << "; the most any slot needs is " << deg(most) << ", UAV "
     << most_id << "'s; a slot needs the bound only above g·tan " << bound_deg << " / |w_r| = "
     << fmt("%.1f", d.gravity_mps2 * std::tan(bound) / std::abs(w)) << " m/s).";
  if (most < bound && !ts.saturating_ids.empty()) {
    // Every slot's steady turn is within the bound: who saturates does so in a transient.
    std::vector<std::string> steps;
    std::vector<int> shown = ts.saturating_ids;
    if (std::find(shown.begin(), shown.end(), id) == shown.end()) shown.push_back(id);
    for (int other : shown)
      if (const std::optional<SlotMotion> m = slotInTurn(d, other, w))
        steps.push_back("UAV " + std::to_string(other) + " " + headingStepWords(*m, w));
    os << " Where UAVs reach the bound it is a transient: when the turn starts, a slot's heading "
          "steps by atan(w_r·y / (v_r − w_r·x)), into the turn for slots ahead of the reference "
          "point, out of it for slots behind (" << join(steps, ", ") << ").";
  }
  if (o.right_m != 0) {
    const SlotMotion mirrored = *slotInTurn(d, id, -w);
    os << " In the mirrored turn (w_r = " << fmt("%+g", -w) << " rad/s) " << uav
       << "'s slot would be " << (w * o.right_m > 0 ? "on the outside" : "on the inside")
       << " and need " << deg(std::abs(mirrored.roll_rad))
       << (std::abs(mirrored.roll_rad) < bound ? ", still below the bound" : ", the bound")
       << ".";
  }
  if (id == kPaperTurnUav && most < bound && std::abs(slotInTurn(d, id, -w)->roll_rad) < bound)
    os << " The saturation of UAV 4 in the paper's Fig. 9 does not follow from the geometry of "
          "this turn, on either side (the paper gives no weights).";
  return os.str();
}

// "the turn (100, 150] s, w_r = -0.03 rad/s".
std::string turnWindow(const TurnSegment& turn) {
  return "the turn (" + fmt("%g", turn.from_s) + ", " + fmt("%g", turn.to_s) + "] s, w_r = " +
         fmt("%g", turn.rate_radps) + " rad/s";
}

// The paper's claim: the roll of UAV 4 (Fig. 9) saturates. It is judged on that UAV; which
// others saturate depends on where their slots sit in the turn, and is listed.
void rollSaturates(std::ostringstream& os, const RunData& d, const TurnStats& ts,
                   const TurnSegment& turn, const std::string& bound) {
  const std::string window = turnWindow(turn);
  const int judged = d.by_uav.count(kPaperTurnUav) ? kPaperTurnUav : d.uav_id;
  const std::string uav = "UAV " + std::to_string(judged);
  const TurnRoll& roll = ts.roll.at(judged);
  std::vector<int> others;
  for (int other : ts.saturating_ids)
    if (other != judged) others.push_back(other);
  const bool pass = roll.saturated_rows > 0;
  os << "- " << verdict(pass)
     << " Roll saturates in the sharp turn (paper: the roll of UAV 4 reaches its bound, "
        "Fig. 9): "
     << (pass ? "" : "not reproduced for " + uav + ": ")
     << (judged == kPaperTurnUav ? "" : "the run has no UAV 4, judged on " + uav +
                                        ", the inputs figure's; ")
     << "in " << window << ", " << uav;
  if (pass)
    os << "'s commanded roll is at " << bound << " for " << roll.saturated_rows << " steps ("
       << fmt("%.1f", roll.saturated_rows * d.dt_s) << " s, first at t = "
       << fmt("%.1f", roll.first_sat_t) << " s)";
  else
    os << "'s largest |γ^c| is " << fmt("%.1f", roll.peak_deg) << "°, below the " << bound
       << " bound";
  os << "; other UAVs at the bound: " << saturatingList(ts, others, d.dt_s) << ".";
  if (!pass) {
    os << " Why: " << notReproducedWhy(d, ts, judged, turn.rate_radps);
  } else if (const auto slot = slotInTurn(d, judged, turn.rate_radps);
             slot && std::abs(slot->roll_rad) < d.bounds.roll_max_rad) {
    os << " " << uav << "'s slot (" << offsetWords(d.offsets.at(judged)) << ", "
       << sideWords(d.offsets.at(judged), turn.rate_radps) << ") needs "
       << deg(std::abs(slot->roll_rad))
       << " in the steady turn, below the bound: its saturation is a transient (its slot's "
          "heading steps by "
       << headingStepWords(*slot, turn.rate_radps)
       << " when the turn starts, by as much the other way when it ends).";
  }
  os << "\n";
}

void errorsGrowThenRecover(std::ostringstream& os, const RunData& d, const TurnStats& ts) {
  double worst_final = 0;
  for (const auto& [id, rows] : d.by_uav)
    worst_final = std::max(worst_final, rows.back().distance_error_m);
  const bool grow = ts.max_error > d.formation_tolerance_m;
  const bool recover = worst_final < d.formation_tolerance_m;
  os << "- " << verdict(grow && recover)
     << " Errors grow in the sharp turn, then recover (paper: the formation cannot be held "
     << "through it): largest distance error " << fmt("%.1f", ts.max_error) << " m (UAV "
     << ts.max_error_id << " at t = " << fmt("%.1f", ts.max_error_t) << " s) in "
     << "the turn and the 25 s after it, against "
     << fmt("%.1f", ts.error_before) << " m just before; worst final error " << fmt("%.2f", worst_final) << " m (tolerance "
     << fmt("%g", d.formation_tolerance_m) << " m).\n";
}

void turnNote(std::ostringstream& os, const RunData& d, const TurnStats& ts,
              const std::string& window, const std::string& bound) {
  const TurnRoll& roll = ts.roll.at(d.uav_id);
  os << "- Note: in " << window << ", UAV " << d.uav_id << "'s largest |γ^c| is "
     << fmt("%.1f", roll.peak_deg) << "° (at " << bound << " for " << roll.saturated_rows
     << " steps; UAVs at the bound: "
     << (ts.saturating_ids.empty() ? "none" : idList(ts.saturating_ids))
     << "); largest distance error in it and the 25 s after " << fmt("%.1f", ts.max_error)
     << " m (UAV " << ts.max_error_id << " at t = " << fmt("%.1f", ts.max_error_t) << " s).\n";
}

}  // namespace

void turnVerdicts(std::ostringstream& os, const RunData& d, const PlotOptions& o) {
  const bool sharp = o.expect_roll_saturation || d.name.find("sharp") != std::string::npos;
  const TurnSegment* turn = sharpestTurn(d);
  if (sharp && !turn) {
    const std::string why = d.have_scenario ? "the scenario has no turn"
                                            : "the turn schedule is unknown (scenario file not "
                                              "available, see the notes)";
    os << "- **N/A** Roll saturates in the sharp turn: cannot be checked, " << why << ".\n"
       << "- **N/A** Errors grow in the sharp turn, then recover: cannot be checked, " << why
       << ".\n";
    return;
  }
  if (!turn) return;
  const TurnStats ts = turnStats(d, turn->from_s, turn->to_s);
  const std::string bound = "±" + fmt("%g", d.bounds.roll_max_rad * 180 / M_PI) + "°";
  if (sharp) {
    rollSaturates(os, d, ts, *turn, bound);
    errorsGrowThenRecover(os, d, ts);
  } else {
    turnNote(os, d, ts, turnWindow(*turn), bound);
  }
}

}  // namespace skein::plots::report
