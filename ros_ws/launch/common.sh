# Shared by every ros_ws/launch/*.sh scenario: environment, discovery limits, then the Python launcher.
# Usage (from a scenario script): source "$(dirname "$0")/common.sh"; launch_graph --name N --tail T [...] "$@"
set -euo pipefail
LAUNCH_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
WS="$(dirname "$LAUNCH_DIR")"
[ -f "$WS/env.sh" ] || { echo "launch: ros_ws/env.sh is missing; run ./ros_ws/setup.sh first" >&2; exit 1; }
set +u
# shellcheck disable=SC1091
source "$WS/env.sh"
set -u
# The graph stays on this computer unless the caller opens it on purpose (see ros_ws/launch/README.md):
# anyone who can reach the DDS domain can publish motor commands.
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-42}"

launch_graph() {
  exec python "$LAUNCH_DIR/graph.py" "$@"     # the script's process is the launcher: its signals reach graph.py
}
