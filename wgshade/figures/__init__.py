"""The notes' figures as tools: comparison sheets, animations, profiles, power curves and
the demo."""
