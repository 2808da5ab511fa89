"""The illumination model in numpy (the reference the tests trust) and the physical model's
hemisphere."""
