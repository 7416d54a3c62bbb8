"""Case studies of tail_control (see tail_dynamics.studies for the convention)."""
