"""`sma run`: the orchestrator, its rig and its scheduling."""
