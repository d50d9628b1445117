# paper_sharp_turn: the paper's second case (Figs. 8-11), as SPEC.md reads it: paper_arrow with
# a sharp left turn w_r = -0.03 rad/s on (100, 150] s instead of the gentle one. The paper shows
# that the formation cannot be held through it: the roll of UAV 4 saturates at roll_max_deg and
# the distance errors grow, then recover after the turn. Everything else is kept identical to
# paper_arrow.yaml (same initial states, weights and seeds), so the two runs differ only in the
# turn.
#
# Units are in the key names: metres, seconds, m/s, rad/s; degrees only where a key ends in
# _deg / _degps. Frame: x east, y north; headings from north, clockwise (90 = east).
# Every key is checked when the file is loaded (skein::loadScenario): unknown keys, values of
# the wrong type, out of range or non-finite are errors that name this file, the key and the
# value. Optional keys left out take the defaults noted beside them (params.hpp, scenario.hpp).
#
# Where a number comes from:
#   [paper]    the paper's value (Table 1, section 4), converted from km to m
#   [default]  equals the built-in default (ControllerParams / RandomInitParams); written out so
#              that the file says everything a run depends on
#   [drawn]    drawn once with drawInitialStates (see `uavs` below) and kept as numbers

name: paper_sharp_turn
duration_s: 200        # [paper] 400 steps of dt_s
dt_s: 0.5              # [paper] Ts, the control period
horizon: 5             # [paper] N, prediction steps (1 .. 20)
seed: 1                # default seed of every seeded part (delay.seed falls back to it)

# The virtual reference point, (2.2) in the heading convention of (2.1).
reference:
  x_m: 3000            # [paper] start (3, 4) km
  y_m: 4000
  heading_deg: 90      # [paper] psi_r0 = 90 deg: flies east
  speed_mps: 150       # [paper] v_r; must lie within controller.bounds
  # Turn-rate schedule w_r(t), (4.1): zero outside the listed segments. A segment holds on
  # (from_s, to_s]; segments may touch but not overlap. rate_radps > 0 turns right.
  turns:
    - {from_s: 100, to_s: 150, rate_radps: -0.03}  # [paper] the sharp left turn (Fig. 8)

# Formation slots in the reference frame: offset_m = [right, forward] (x^dr, y^dr of (2.4)).
# initial: the state at t = 0; speed within the speed bounds, |roll| within roll_max_deg, and
# outside every obstacle. SPEC.md: "random" in the paper, committed here as numbers, all at
# least 2 d_D = 400 m apart.
# [drawn] the same numbers as paper_arrow.yaml (see the reasoning there):
# drawInitialStates(scenario, seed 6) with the random_init box below, rounded to 0.1 m, 0.1 deg
# and 0.1 m/s; UAV 4 must go around obstacle 0 while forming up. Closest pair: 487 m.
uavs:
  - id: 1
    offset_m: [0, 577]        # [paper] (0, 0.577) km: the tip of the arrow
    initial: {x_m: 2716.2, y_m: 3699.5, heading_deg: 108.2, speed_mps: 162.3, roll_deg: 0}
  - id: 2
    offset_m: [-250, 144]     # [paper] (-0.25, 0.144) km
    initial: {x_m: 1216.2, y_m: 5127.7, heading_deg: 91.7, speed_mps: 151.7, roll_deg: 0}
  - id: 3
    offset_m: [250, 144]      # [paper] (0.25, 0.144) km
    initial: {x_m: 237.2, y_m: 3245.2, heading_deg: 61.2, speed_mps: 164.9, roll_deg: 0}
  - id: 4
    offset_m: [-500, -288]    # [paper] (-0.5, -0.288) km
    initial: {x_m: 1671.4, y_m: 5302.1, heading_deg: 98.6, speed_mps: 158.3, roll_deg: 0}
  - id: 5
    offset_m: [500, -288]     # [paper] (0.5, -0.288) km
    initial: {x_m: 1926.1, y_m: 3824.5, heading_deg: 107.0, speed_mps: 144.1, roll_deg: 0}

# Static circular obstacles (default: none).
obstacles:
  - {x_m: 5000, y_m: 6000, radius_m: 1000}   # [paper] centre (5, 6) km, R 1 km
  - {x_m: 3000, y_m: 2000, radius_m: 500}    # [paper] centre (3, 2) km, R 0.5 km
  - {x_m: 6500, y_m: 3000, radius_m: 400}    # [paper] centre (6.5, 3) km, R 0.4 km

# Emulated communication: a plan used at step k was stamped k - 1 - d, d drawn per
# (receiver, sender, step) from min_steps .. max_steps; drop_probability loses plans.
delay:
  min_steps: 0            # [default] 0
  max_steps: 2            # [paper] d_max = 2 (default 0)
  drop_probability: 0     # [default] 0, in [0, 1]
  # seed: 1               # default: the top-level seed

# "In formation" for the summary: distance error below formation_tolerance_m for at least
# formation_hold_s without a break.
formation_tolerance_m: 50   # [default] 50
formation_hold_s: 20        # [default] 20

# The box --random-init draws from, relative to the reference start and heading.
random_init:
  behind_m: 3000                 # [default] along the heading: from -behind_m ...
  ahead_m: 500                   # [default] ... to +ahead_m
  half_width_m: 2500             # [default] across: +-half_width_m
  heading_spread_deg: 30         # [default] reference heading +- this
  speed_min_mps: 130             # [default] (clamped into controller.bounds)
  speed_max_mps: 170             # [default]
  min_obstacle_clearance_m: 300  # [default] start at least this far outside every obstacle
  max_attempts: 100000           # [default] per UAV, then loading fails

# The NMPC of (3.9)-(3.10). Every sub-map and key is optional (defaults: params.hpp).
# horizon and dt_s are taken from the top level.
controller:
  vehicle:                      # (2.1), Table 1
    speed_lag_s: 3.2            # [paper] alpha_v
    roll_lag_s: 0.6             # [paper] alpha_gamma (Table 1: alpha_r)
    gravity_mps2: 9.81          # [paper] g
  bounds:                       # (3.10), Table 1: on the commands v^c, gamma^c
    speed_min_mps: 100          # [paper]
    speed_max_mps: 200          # [paper]
    roll_max_deg: 30            # [paper] |gamma^c| <= 30 deg
    speed_rate_max_mps2: 20     # [paper] |dv^c| <= 20 m/s^2 * dt_s per step
    roll_rate_max_degps: 20     # [paper] |dgamma^c| <= 20 deg/s * dt_s per step
  # Weights of (3.2); the paper gives none. Errors are in SI (m, rad, m/s), the cost is
  # dimensionless, and every weight is per unit squared and per prediction step.
  # [default] Read as "what costs 1 per step": q_position 1e-4 -> a 100 m position error;
  # q_heading 0.5 -> a 1.4 rad (81 deg) heading error; q_speed 1e-3 -> 32 m/s; p_speed 1e-4 ->
  # 100 m/s of commanded speed off v_r; p_roll 0.05 -> 4.5 rad (never reached: roll is
  # bounded to 0.52 rad), so p_roll only damps the roll command around the turn's roll.
  # The terminal weights qn_* (s = N) are larger so that the plan ends heading for the slot.
  # TODO(lead): the reasoning behind these values (tuning runs) belongs here.
  weights:
    q_position: 1.0e-4          # [default] per m^2
    q_heading: 0.5              # [default] per rad^2 (heading error wrapped to (-pi, pi])
    q_speed: 1.0e-3             # [default] per (m/s)^2
    qn_position: 5.0e-4         # [default] terminal, per m^2
    qn_heading: 2.0             # [default] terminal, per rad^2
    qn_speed: 1.0e-3            # [default] terminal, per (m/s)^2
    p_speed: 1.0e-4             # [default] per (m/s)^2 of v^c - v_r
    p_roll: 0.05                # [default] per rad^2 of gamma^c - atan(v_r w_r / g)
  # (3.3), (3.4): active iff clearance < danger_distance_m and heading-line clearance <
  # min_clearance_m, decided at step k. L_o = sum_s -a (l^s(k+s) - l_M): weight_per_m is a,
  # cost per metre of clearance per step (the paper's a = 1000 is in its own, unstated, units).
  obstacle_penalty:
    danger_distance_m: 2000     # [paper] l_D = 2 km
    min_clearance_m: 100        # [paper] l_M = 100 m
    weight_per_m: 0.02          # [default] a, rescaled to the SI weights above
  # (3.5)-(3.7): pairs closer than 2 * protection_radius_m are considered; a collision is a
  # distance below 2 * collision_radius_m. weight_per_m is b, per metre per step.
  inter_uav_penalty:
    protection_radius_m: 200    # [paper] d_D
    collision_radius_m: 20      # [paper] d_M
    weight_per_m: 0.02          # [default] b, rescaled like a
  solver:                       # NLopt SLSQP
    max_iterations: 100         # [default] bound on objective evaluations per solve
    max_time_s: 0.25            # [default] wall-clock bound per solve (half of dt_s)
    ftol_rel: 1.0e-10           # [default]
    xtol_rel: 1.0e-8            # [default]
    model_substeps: 2           # [default] RK4 sub-steps per dt_s in the prediction model
    plant_substeps: 8           # [default] RK4 sub-steps of the simulated vehicle (>= model)
    analytic_gradients: true    # [default] false: central finite differences
    warm_start: true            # [default] start from the shifted previous plan
  max_plan_age_steps: 5         # [default] older neighbour plans are stale and not used
