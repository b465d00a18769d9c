"""The virtual rig: the real firmware on host shims, an emulated ADS1115 and bench physics, on a pty."""
