"""Radiosity: the notes' colour bleeding, solved by progressive refinement on the device."""
