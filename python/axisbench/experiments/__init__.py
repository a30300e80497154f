"""Studies: study files (study), the runner (run) and their summaries (summarize)."""
