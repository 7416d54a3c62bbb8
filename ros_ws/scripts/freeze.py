"""Print the pip-installed distributions of this interpreter as ``name==version`` lines.

``pip freeze`` also lists the egg-info metadata that the ROS wheels carry for
their bundled packages (``rclpy``, ``std_msgs`` ...), which are not
installable distributions; only distributions recorded by an installer count.
Usage: python ros_ws/scripts/freeze.py > ros_ws/requirements.lock
"""
from importlib import metadata

lines = set()
for dist in metadata.distributions():
    installer = (dist.read_text("INSTALLER") or "").strip()
    name = dist.metadata["Name"]
    if installer and name.lower() != "pip":
        lines.add(f"{name}=={dist.version}")
print("# Full pinned closure of requirements.in: python ros_ws/scripts/freeze.py > ros_ws/requirements.lock")
print("\n".join(sorted(lines, key=str.lower)))
