# One MPC tick: what the solver did, what the safety layer did, and the plan (on `mpc_diagnostics`).

# stamp: the stamp of the tip_deflection measurement this tick answered.
std_msgs/Header header

# Solver status [-]; mirrors sma_mpc_controller.status.SolverStatus.
uint8 STATUS_SOLVED=0
uint8 STATUS_MAX_ITERATIONS=1
uint8 STATUS_INFEASIBLE=2
uint8 STATUS_NUMERICAL_ERROR=3
uint8 STATUS_NOT_SOLVED=4
uint8 STATUS_INVALID_SOLUTION=5
uint8 status
# Name of that status, e.g. "SOLVED" [-].
string status_name
# Solver back end, e.g. "daqp" [-].
string solver_name
# Solver iterations this tick [-].
uint32 iterations
# Time the QP solver took [s].
float64 solve_time
# Whole tick: state estimate, QP vectors, solve and safety layer [s].
float64 tick_time
# QP objective at the solution, u'Hu + 2 x0'G'u plus the slack penalty, in the QP's normalised units [-].
float64 objective

# Largest excess over the soft temperature limits that the plan allows [K].
float64 slack_temperature
# Largest excess over the soft power limits that the plan allows [W].
float64 slack_power

# Voltage the solver planned for this tick, before the safety layer [V]; NaN when there was no plan.
float64 planned_voltage
# Voltage published on voltage_command this tick [V].
float64 voltage

# Safety layer action [-]; mirrors sma_mpc_controller.safety.SafetyAction.
uint8 SAFETY_NONE=0
uint8 SAFETY_CLAMPED=1
uint8 SAFETY_SHIFTED_PLAN=2
uint8 SAFETY_ZERO_SOLVER_FAILURE=3
uint8 SAFETY_ZERO_NON_FINITE=4
uint8 SAFETY_ZERO_STALE_DATA=5
uint8 SAFETY_ZERO_OVER_TEMPERATURE=6
uint8 SAFETY_ZERO_IMPLAUSIBLE=7
uint8 SAFETY_ZERO_BAD_STAMP=8
uint8 SAFETY_ZERO_SEVERAL_SOURCES=9
uint8 safety_action
# True when the published voltage is not the solver's first planned input [-].
bool fallback_active
# True when the lower temperature limit was out of reach and lifted for this tick: the plan damps
# within the other limits (the upper ones never yield) and the floor is tried again after a while.
bool floor_yielded

# Online thermal adaptation of the Joule model (sma_mpc_controller.adaptation); NaN when it is off or
# the tick made no plan.
# Each wire's [positive, negative] heating per watt (its resistance and heat capacity), as a factor of the
# model's, and its standard deviation [-].
float64[] wire_heating_factor
float64[] wire_heating_factor_std
# Each wire's [positive, negative] cooling rate, as a factor of the model's, and its standard deviation [-].
float64[] wire_cooling_factor
float64[] wire_cooling_factor_std
# The true ambient less the model's, and its standard deviation [K].
float64 ambient_offset
float64 ambient_offset_std
# How far inside the band each wire's [positive, negative] limits are held for what is uncertain of its
# free response; the heating factor's uncertainty tightens them further, through the factor the limits use [K].
float64[] limit_margin

# Predicted tip deflection q(k+1) .. q(k+np) [m].
float64[] predicted_deflection
# Predicted wire temperature T(k+1) .. T(k+np) [degC].
float64[] predicted_temperature
# Predicted wire power P(k+1) .. P(k+np) [W].
float64[] predicted_power

# Ticks since activation whose computation took longer than the sample period [-].
uint32 deadline_misses

# Ticks since activation on which each safety rule acted [-]: readings refused as non-finite, as
# stamped in the future (or with a non-finite stamp, also counted when refused on arrival), as
# outside their plausible range; ticks with stale data, over the temperature cutoff; solver
# failures of any kind, and among them answers flagged solved that broke the QP's own limits.
uint32 rejected_non_finite
uint32 rejected_bad_stamp
uint32 rejected_implausible
uint32 stale_data_ticks
uint32 over_temperature_ticks
uint32 solver_failures
uint32 invalid_solutions
# Sensor messages dropped on arrival as malformed (their bytes are not the message's CDR) [-].
uint32 rejected_malformed
# Times the real-time command watchdog published 0 V because no command had gone out for 3 periods [-].
uint32 watchdog_trips
# Ticks given 0 V because a sensor topic had more than one publisher [-].
uint32 several_sources_ticks
