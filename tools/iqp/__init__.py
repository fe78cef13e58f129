"""iqproof host tools: configuration, build, binding and report helpers (host only)."""
