#!/usr/bin/env bash
# The README's main command (until the distributed rig lands): installs, builds, and runs a
# tuning session in-process, printing theta per task. Arguments pass to ffrig-session.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh >/dev/null
exec build/bin/ffrig-session "$@"
