#include "skein/controller/params_table.hpp"

#include <cstring>

namespace skein {

// A member of ControllerParams that is in no table entry would not travel in the DDS Mission
// (the agents would fly another controller than skein-sim): these sizes count the members.
static_assert(sizeof(VehicleParams) == 3 * sizeof(double) &&
                  sizeof(InputBounds) == 5 * sizeof(double) &&
                  sizeof(TrackingWeights) == 8 * sizeof(double) &&
                  sizeof(ObstaclePenaltyParams) == 3 * sizeof(double) &&
                  sizeof(InterUavPenaltyParams) == 3 * sizeof(double) &&
                  sizeof(SafetyParams) == 4 * sizeof(int) + 3 * sizeof(double) &&  // three ints, two bools, padded
                  sizeof(SolverOptions) == 48 && sizeof(ControllerParams) == 296,
              "a controller parameter was added: list it in SKEIN_CONTROLLER_PARAMETERS");

bool ParamSpec::required() const { return std::strncmp(key, "controller.", 11) != 0; }

double ParamSpec::fileValue(const ControllerParams& p) const {
  return kind == ParamKind::kDegrees ? radToDeg(get(p)) : get(p);
}

const ParamSpec* findParam(const std::string& key) {
  for (const ParamSpec& s : kControllerParams)
    if (key == s.key) return &s;
  return nullptr;
}

const char* shortKey(const char* key) {
  const char* dot = std::strrchr(key, '.');
  return dot == nullptr ? key : dot + 1;
}

namespace {

std::string defaultText(const ParamSpec& s, const ControllerParams& d) {
  if (s.required()) return "required";
  const double v = s.get(d);
  switch (s.kind) {
    case ParamKind::kBoolean: return v != 0 ? "true" : "false";
    case ParamKind::kChoice: return std::string("`") + s.choices[static_cast<std::size_t>(v)] + "`";
    default: return formatNumber(s.fileValue(d));
  }
}

// "(0, 80)", "[1, 20]", "> 0", "> speed_min_mps", "[model_substeps, 200]", "safe, paper".
std::string rangeText(const ParamSpec& s) {
  if (s.kind == ParamKind::kBoolean) return "true, false";
  if (s.kind == ParamKind::kChoice) {
    std::string out;
    for (std::size_t i = 0; i < s.choice_count; ++i) out += (i ? ", " : "") + std::string(s.choices[i]);
    return out;
  }
  Range r = s.range;
  if (s.floor.key != nullptr) {
    r.lo_name = shortKey(s.floor.key);
    r.lo_open = s.floor.strict;
  }
  return r.text();
}

}  // namespace

std::string controllerParameterTable() {
  const ControllerParams defaults;
  std::string out =
      "| key | unit | default | range | meaning | why this range |\n"
      "|---|---|---|---|---|---|\n";
  for (const ParamSpec& s : kControllerParams) {
    const std::string unit = *s.unit != '\0' ? std::string(" ") + s.unit + " " : " ";
    out += std::string("| `") + s.key + "` |" + unit + "| " + defaultText(s, defaults) + " | " +
           rangeText(s) + " | " + s.meaning + " | " + s.why + " |\n";
  }
  return out;
}

}  // namespace skein
