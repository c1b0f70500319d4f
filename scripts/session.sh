#!/usr/bin/env bash
# The tuning session in-process (ffrig-session, no bus; `scripts/rig demo` runs it on the rig's
# processes and is the README's main command): installs, builds, prints theta per task.
# Arguments pass to ffrig-session.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh >/dev/null
exec build/bin/ffrig-session "$@"
