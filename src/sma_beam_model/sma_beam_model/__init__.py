"""Models of the SMA-actuated cantilever beam (Takács et al.), pure numpy/scipy, no ROS."""
