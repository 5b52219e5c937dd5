"""What the SMA beam nodes share on the ROS side."""
