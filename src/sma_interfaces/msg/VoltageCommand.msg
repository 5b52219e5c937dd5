# Amplifier input voltage commanded by the MPC (published on `voltage_command`).

# stamp: the stamp of the tip_deflection measurement this command answers.
std_msgs/Header header

# Amplifier input voltage u [V]; positive heats one wire, negative the other (rectifier, Sect. 2).
float64 voltage
