"""A run's report (report.json and report.png) from its bags."""
