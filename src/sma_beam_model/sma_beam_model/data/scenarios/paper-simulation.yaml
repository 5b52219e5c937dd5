# Sect. 5, Fig. 6: MPC with the thermal model's temperature and power limits, simulated on the
# eq. 29 models. Temperature and power limits are soft (from 50 degC with at most 1 W the wire
# cools, so they cannot always be met); the voltage limits are hard.
format: sma-scenario/1
name: paper-simulation
description: "Paper Sect. 5 / Fig. 6: thermally constrained MPC in simulation"
model: paper-eq29
sample_time_s: 0.01
duration_s: 30.0
ambient_temperature_c: 22.0
mode: closed_loop
controller:
  horizon: 10
  output_weight: 1.0        # Q = Cd' Cd, deflection in metres
  input_weight: 1.0e-9      # R
  voltage_min_v: -8.0
  voltage_max_v: 8.0
  temperature_min_c: 50.0
  temperature_max_c: 55.0
  power_min_w: 0.0
  power_max_w: 1.0
  soft_state_limits: true
initial:
  deflection_m: 0.005
  velocity_m_s: 0.0
  temperature_c: 50.0
  power_w: 0.0
plant:
  kind: linear              # or physical: Joule heating u^2/R through the rectifier
  step_s: 0.001             # the plant integrates at 1 ms, finer than Ts
  deflection_noise_m: 2.0e-6
  temperature_noise_c: 0.02
  power_noise_w: 0.002
  seed: 29
