"""Benchmarks through real ROS graphs (`sma bench-graph`, `bench-flood`, `bench-shield`)."""
