# paper-simulation's settings on the physical plant: Joule heating u^2/R through the rectifier,
# the positive half of u heating one wire and the negative half the other (Sect. 2), with the
# same Joule model inside the MPC (thermal.kind joule), so that it keeps both wires in the band.
# The power limits of eq. 5's power state have no counterpart here (each wire's power is u^2/R,
# bounded by the voltage limits), so they are left out.
format: sma-scenario/1
name: physical-simulation
description: "paper-simulation on Joule-heated wires, with the Joule thermal model in the MPC"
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
  temperature_min_c: 50.0   # both wires
  temperature_max_c: 55.0
  power_min_w: null
  power_max_w: null
  soft_state_limits: true
thermal:
  kind: joule
initial:
  deflection_m: 0.005
  velocity_m_s: 0.0
  temperature_c: 50.0       # both wires
  power_w: 0.0
plant:
  kind: physical
  step_s: 0.001
  deflection_noise_m: 2.0e-6
  temperature_noise_c: 0.02
  power_noise_w: 0.002
  seed: 29
