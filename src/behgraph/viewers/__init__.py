"""Looking at recorded runs in other tools: Rerun (`rerun_log`, `rerun_live`)."""
