"""The seeded evaluation protocol: episode sets, parallel runs, metrics with confidence intervals."""
