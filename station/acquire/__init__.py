"""Acquisition: transport, wire protocol decoding, the rig client, calibration, the acquisition loop."""
