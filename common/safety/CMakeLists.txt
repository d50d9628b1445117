# Safe mode beyond the paper (docs/safe-mode.md): the safe controller (its shaping, hard rows
# and choice of the flown plan), the form-up guide, the arrival envelope, the escape side, and
# the start-feasibility test.
skein_core_library(skein_safety
  src/safety_rows.cpp src/safe_controller.cpp src/safe_controller_rows.cpp src/escape_side.cpp
  src/formup_guide.cpp src/arrival_envelope.cpp src/start_feasibility.cpp
  src/start_feasibility_text.cpp src/start_manoeuvre.cpp)
target_link_libraries(skein_safety PUBLIC skein::controller)
