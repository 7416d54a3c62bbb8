"""MuJoCo models of the RMLeg quadruped and biped, gaits and plant nodes."""
