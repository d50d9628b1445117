# paper_arrow: the paper's arrow formation of section 4 (Figs. 4-7), as docs/paper.md reads it.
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

name: paper_arrow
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
    - {from_s: 100, to_s: 175, rate_radps: 0.02}   # [paper] the gentle right turn

# Formation slots in the reference frame: offset_m = [right, forward] (x^dr, y^dr of (2.4)).
# initial: the state at t = 0; speed within the speed bounds, |roll| within roll_max_deg, and
# outside every obstacle. docs/paper.md: "random" in the paper, committed here as numbers, all at
# least 2 d_D = 400 m apart.
# [drawn] drawInitialStates(scenario, seed 17) with the random_init box below, i.e. what
# `skein-sim --random-init 17` flies, rounded to 0.1 m, 0.1 deg, 0.1 m/s. Chosen among seeds
# 1..40 as the one where UAV 4 spends the most steps in obstacle mode (it starts north-west of
# obstacle 0 and goes around it while forming up, as in Fig. 4) and the run meets every figure.
uavs:
  - id: 1
    offset_m: [0, 577]        # [paper] (0, 0.577) km: the tip of the arrow
    initial: {x_m: 3227.6, y_m: 4369.3, heading_deg: 113.3, speed_mps: 146.7, roll_deg: 0}
  - id: 2
    offset_m: [-250, 144]     # [paper] (-0.25, 0.144) km
    initial: {x_m: 1638.6, y_m: 4073.6, heading_deg: 98.4, speed_mps: 147.7, roll_deg: 0}
  - id: 3
    offset_m: [250, 144]      # [paper] (0.25, 0.144) km
    initial: {x_m: 1387.7, y_m: 2859.5, heading_deg: 62.1, speed_mps: 139.4, roll_deg: 0}
  - id: 4
    offset_m: [-500, -288]    # [paper] (-0.5, -0.288) km
    initial: {x_m: 1364.2, y_m: 5738.0, heading_deg: 81.5, speed_mps: 159.6, roll_deg: 0}
  - id: 5
    offset_m: [500, -288]     # [paper] (0.5, -0.288) km
    initial: {x_m: 54.3, y_m: 2186.4, heading_deg: 83.3, speed_mps: 147.0, roll_deg: 0}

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
  # How UAVs keep apart. safe [default]: the paper's cost, plus hard constraints that
  # every UAV keeps on its own, from the plans it received: each pair stays separation_m apart at
  # every step of a look-ahead of lookahead_steps (planes between the pair's plans, both UAVs take
  # them), and each UAV keeps obstacle_margin_m outside every obstacle on an escape turn (roll to
  # the bound away from it, speed to the minimum) over obstacle_lookahead_steps after the horizon.
  # Slots' desired heading, speed and roll follow their own motion in turns. paper: the paper's
  # method only, (3.2)-(3.8) (soft penalties, the lower-priority UAV avoids).
  avoidance: safe               # [default] safe | paper
  safety:                       # safe mode only
    lookahead_steps: 20         # [default] L: points of the published plan (10 s)
    obstacle_lookahead_steps: 40  # [default] steps of the escape turns checked (20 s)
    moving_lookahead_steps: 80  # [default] the same, and fast and level escapes too, against moving obstacles (40 s)
    separation_m: 120           # [default] hard pair separation, > 2 d_M = 40 m (3x, for delays and sampling)
    obstacle_margin_m: 60       # [default] hard clearance from an obstacle's edge
    # Far from its slot with an obstacle in the way, a UAV tracks a form-up path planned round
    # it over 60 s (a manoeuvre then pursuit, the one that arrives first) instead of the slot.
    formup_guide: true          # [default]
    # Heading for its slot's track more steeply than an arc at 18 deg of roll can turn onto it
    # (it would overshoot by a kilometre at 200 m/s), a UAV tracks that arc instead.
    arrival_envelope: true      # [default]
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
  # dimensionless, every weight is per unit squared and per prediction step.
  # Why these values (tuning runs of paper_arrow, paper_sharp_turn and --random-init 1..20):
  # - With N = 5 the horizon is 2.5 s, while a 30 deg turn at 150 m/s has a 4 km radius: the
  #   position error alone cannot see an overshoot coming, and UAVs fly +-30 deg roll limit
  #   cycles of +-400 m around the slot (q_heading 0.5: one UAV never formed). A strong heading
  #   weight acts as a look-ahead: at equilibrium the UAV steers about e_lat / L towards the
  #   slot line with L ~ 600 m, which damps the approach (every UAV formed in every run).
  # - The price is a steady error in turns: the desired heading is psi_r (2.4, docs/paper.md), but a
  #   slot 577 m ahead of the reference point flies 4.4 deg off psi_r at w_r = 0.02 rad/s, so UAV 1
  #   holds ~48 m behind its slot in the gentle turn (UAVs 4/5: ~33 m, 2/3: ~16 m). Lower heading
  #   weights cut that error but brought back overshoots and collisions in the random runs; 4x the
  #   position weights cut it to 10 m but made the form-up aggressive (13/20 runs formed, 8
  #   collisions).
  # - q_speed and p_speed are small: the speed needed to close an along-track gap must not be
  #   fought; p_roll only damps the roll command around the turn's roll.
  weights:
    q_position: 1.0e-4          # [default] per m^2
    q_heading: 20               # [default] per rad^2 (heading error wrapped to (-pi, pi])
    q_speed: 1.0e-3             # [default] per (m/s)^2
    qn_position: 5.0e-4         # [default] terminal, per m^2
    qn_heading: 80              # [default] terminal, per rad^2
    qn_speed: 1.0e-3            # [default] terminal, per (m/s)^2
    p_speed: 1.0e-4             # [default] per (m/s)^2 of v^c - v_r
    p_roll: 0.05                # [default] per rad^2 of gamma^c - atan(v_r w_r / g)
  # (3.3), (3.4): active iff clearance < danger_distance_m and heading-line clearance <
  # min_clearance_m, decided at step k. L_o = sum_s -a (l^s(k+s) - l_M): weight_per_m is a,
  # cost per metre of clearance per step (the paper's a = 1000 is in its own, unstated, units).
  obstacle_penalty:
    danger_distance_m: 2000     # [paper] l_D = 2 km
    min_clearance_m: 100        # [paper] l_M = 100 m
    # a = 30 per m per step: it must beat the tracking pull of a UAV up to ~4 km from its slot
    # (2 (4 q_position + qn_position) e = 7 per m at 4 km). With a <= 10 UAVs still turned into
    # obstacles that lay between them and their slots (15 incursion rows in 20 random runs).
    weight_per_m: 30            # [default] a
  # (3.5)-(3.7): pairs closer than 2 * protection_radius_m are considered; a collision is a
  # distance below 2 * collision_radius_m. weight_per_m is b, per metre per step.
  inter_uav_penalty:
    protection_radius_m: 200    # [paper] d_D
    collision_radius_m: 20      # [paper] d_M
    # b = 0.15 per m per step: a constant push over the whole 400 m zone. Larger b blocks a UAV
    # that must pass between formed UAVs to reach its slot (b = 1: 6/20 random runs formed by
    # 150 s); smaller b lets a fast UAV overtake through a formed one (b = 0.1: 1 collision).
    weight_per_m: 0.15          # [default] b
  solver:                       # NLopt SLSQP
    max_iterations: 100         # [default] bound on objective evaluations per solve
    max_time_s: 0.25            # [default] bound per solve in the thread's CPU time (half of dt_s)
    ftol_rel: 1.0e-7            # [default] relative cost change that ends a solve
    xtol_rel: 1.0e-6            # [default] relative input change that ends a solve
    model_substeps: 2           # [default] RK4 sub-steps per dt_s in the prediction model
    plant_substeps: 8           # [default] RK4 sub-steps of the simulated vehicle (>= model)
    analytic_gradients: true    # [default] false: central finite differences
    warm_start: true            # [default] start from the shifted previous plan
  max_plan_age_steps: 5         # [default] older neighbour plans are stale and not used
