"""Where the tests' files are: the repository's scenes, and the pictures kept beside the tests."""

from __future__ import annotations

import os

TESTS = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(TESTS)
SCENES = os.path.join(ROOT, "scenes")
RAYSHADE = os.path.join(TESTS, "rayshade")   # Rayshade 4.0's own pictures of its scenes
