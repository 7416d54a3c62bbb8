#!/usr/bin/env bash
# Run the benchmarks and write out/bench.json (flat JSON of named figures).
#   ./ros_ws/bench.sh            all benchmarks
#   ./ros_ws/bench.sh r3rt       only the named modules (merged into the existing file)
set -euo pipefail
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(dirname "$WS")"
[ -f "$WS/env.sh" ] || { echo "bench: ros_ws/env.sh is missing; run ./ros_ws/setup.sh first" >&2; exit 1; }
set +u
# shellcheck disable=SC1091
source "$WS/env.sh"
set -u
cd "$ROOT"
exec python "$WS/scripts/bench.py" "$@"
