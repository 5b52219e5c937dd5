"""Scenario files, launch files, the `sma` command line and the recorder."""
