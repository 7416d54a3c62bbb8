#!/usr/bin/env bash
# Run the project's jobs on built-in defaults, with no hardware attached.
#   ./ros_ws/run.sh                      every case study (same as 'reproduce all')
#   ./ros_ws/run.sh reproduce NAME...    named case studies (r3rt, usrt, ...); 'reproduce list' lists them
# Results go to out/<study>/ (CSV, PNG, summary.json).
set -euo pipefail
WS="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(dirname "$WS")"
[ -f "$WS/env.sh" ] || { echo "run: ros_ws/env.sh is missing; run ./ros_ws/setup.sh first" >&2; exit 1; }
set +u
# shellcheck disable=SC1091
source "$WS/env.sh"
set -u
cd "$ROOT"
cmd="${1:-reproduce}"
[ $# -gt 0 ] && shift
case "$cmd" in
  reproduce) exec python "$WS/scripts/reproduce.py" "${@:-all}" ;;
  *) echo "run: unknown command '$cmd' (known: reproduce)" >&2; exit 2 ;;
esac
