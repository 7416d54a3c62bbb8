"""Kinematics, dynamics and base loading of the R3RT, USRT and continuum tails (pure Python, no rclpy)."""
