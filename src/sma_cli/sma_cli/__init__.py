"""The `sma` command line: one module per verb, the run orchestrator, the report."""
