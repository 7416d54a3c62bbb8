"""Cable- and rod-driven continuum robot dynamics (dissertation chapter 4)."""
