# Beam tip deflection measured by the laser triangulation sensor (published on `tip_deflection`).

# stamp: when the deflection was sampled; frame_id: the sensor frame.
std_msgs/Header header

# Tip deflection q [m], the deformation model's output y_d (eq. 1-3).
float64 deflection
