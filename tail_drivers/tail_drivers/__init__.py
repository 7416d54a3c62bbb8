"""Teensy/ESCON and load-cell drivers, wire protocol, hardware emulator and MCAP recorder."""
