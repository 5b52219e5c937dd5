# Electrical power into the SMA wires, with the amplifier voltage and current it came from
# (published on `wire_power`).

# stamp: when voltage and current were sampled.
std_msgs/Header header

# Power P = U * I [W], the thermal model's first state (eq. 4-6).
float64 power

# Amplifier output voltage U [V].
float64 voltage

# Amplifier output current I [A].
float64 current
