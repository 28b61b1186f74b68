"""Tables and figures from per-step results (in-process runs or bags)."""
