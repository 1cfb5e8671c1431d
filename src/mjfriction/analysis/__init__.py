"""Analysis tools: closed forms, metrics, stability checks and plots."""
