"""Case studies of the dissertation, one module each, run by ``./ros_ws/run.sh reproduce NAME``.

A study module defines ``main(out_dir: pathlib.Path) -> dict`` that writes its
CSV, PNG and ``summary.json`` into ``out_dir`` and returns the summary.
"""
