"""Benchmarks of tail_control (run by ./ros_ws/bench.sh)."""
