"""What every pass stands on: the device, buffer layouts, readback, shader composition and the
pipeline cache."""
