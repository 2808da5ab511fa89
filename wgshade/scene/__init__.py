"""What to render: the scene's plain dataclasses, its options and the errors of bad input. No GPU
code lives here."""
