# The virtual rig's calibration (and so the bridge's, when it drives the virtual rig).
# Raw DAQ volts to SI: value = gain * volts + offset.
laser: {gain: 0.002, offset: 0.0}          # laser triangulation sensor: 2 mm/V, ±10 V = ±20 mm
voltage_monitor: {gain: 2.0, offset: 0.0}  # amplifier output monitor: 2 V/V
current_monitor: {gain: 1.0, offset: 0.0}  # amplifier current monitor: 1 A/V
temperature: {gain: 10.0, offset: 0.0}     # thermocouple amplifier: 10 degC/V
power: {gain: 10.0, offset: 0.0}           # power transducer: 10 W/V (the plant's power sensor)
amplifier_gain: 2.0                        # amplifier output per DAQ output [V/V]
output_range_v: 5.0                        # DAQ analog output ±5 V (±10 V at the wires)
