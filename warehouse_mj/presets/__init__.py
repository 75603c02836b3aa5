"""Named preset files (YAML): near-miss operator presets and domain-randomization presets."""
