"""Many pictures from a manifest, golden images, and the pytest plugin."""
