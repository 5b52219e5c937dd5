# The MPC node's whole configuration (on `mpc_settings`): published when the node starts and after
# every accepted parameter change, so that a recorded run can be replayed with what it really ran.

# stamp: when these settings took effect (the node's clock: sim time in lockstep).
std_msgs/Header header

# Every parameter of mpc_node as one JSON object, name -> value (a limit that is off is NaN,
# written as the token NaN); the hard ceilings (hard_*) with the values in force [-].
string parameters_json
