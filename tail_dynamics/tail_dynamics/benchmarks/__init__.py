"""Benchmarks, one module each, collected by ``./ros_ws/bench.sh`` into ``out/bench.json``.

A benchmark module defines ``run() -> dict[str, float]`` returning flat named
figures.  Speed targets are ratios against a reference measured in the same
process, never timed assertions in tests.
"""
