# The hardware bridge's shield and device (on `shield_status`): published on every trip and once a
# second, so every trip is recorded.

# stamp: when this status was taken (the bridge's clock).
std_msgs/Header header

# Trip reasons [-]; mirror sma_hardware_bridge.shield.Trip.
uint8 TRIP_NONE=0
uint8 TRIP_NON_FINITE=1
uint8 TRIP_MALFORMED=2
uint8 TRIP_OUT_OF_ORDER=3
uint8 TRIP_STALE_STAMP=4
uint8 TRIP_FUTURE_STAMP=5
uint8 TRIP_WATCHDOG=6
uint8 TRIP_OVER_TEMPERATURE=7
uint8 TRIP_STOPPED=8
uint8 TRIP_IO_ERROR=9
uint8 TRIP_SEVERAL_SOURCES=10
uint8 TRIP_MODEL_OVER_TEMPERATURE=11
uint8 TRIP_SENSOR_DISAGREES=12
# The latest trip, and its name, e.g. "WATCHDOG" [-].
uint8 last_trip
string last_trip_name
# Trips since configure, by reason (index = reason) [-].
uint32[] trips
# Commands clamped to the rig's own voltage limits [-].
uint32 clamped_commands

# True while the bridge is active (the only state in which it drives a non-zero voltage) [-].
bool active
# True while the over-temperature latch holds the wire at 0 V [-].
bool over_temperature_latched
# Whether a wire model (wire_model_file) guards the wire, fed only by the voltages written [-],
# and its hotter wire now, on the hot side of its uncertainty [degC] (NaN without one).
bool wire_guard
float64 modelled_temperature
# The amplifier voltage the shield allows now [V].
float64 output_voltage

# Sample frames from the device [-]: published (while active); dropped as malformed (any reason),
# as not newer than the last (sequence), or as stale (taken more than device_timeout_periods before
# they came: a device that stalled between sampling and sending); times the device fell silent (no
# sample within the timeout).
uint64 samples
uint32 malformed_frames
uint32 sequence_errors
uint32 stale_samples
uint32 device_silences
# True while the device is silent: no measurement is published then [-].
bool device_silent
# What the link dropped before it made a frame [-]: datagrams from another address or port than
# the rig's, serial bytes that failed framing or the CRC.
uint32 link_errors
# Frames that are not the rig's [-]: a wrong MAC, another session, an Ack to no Hello of this
# bridge's, or a rig whose watchdog is longer than the calibration allows. Never published.
uint32 forged_frames
# True while the rig's latest sample says its own watchdog holds 0 V (no valid command came within
# its timeout), and how often that began since configure [-].
bool device_watchdog
uint32 device_watchdog_trips
# While more than one node publishes voltage_command (none is obeyed, 0 V): their names [-].
string[] command_sources
