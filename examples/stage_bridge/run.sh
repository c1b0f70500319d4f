#!/usr/bin/env bash
# A tuning session with examples/stage_bridge in ffrig-plant's place, the way a lab runs its own
# bridge to a stage: `scripts/rig up --without plant --without controller` starts the logger and
# the tuner in the rig's network namespace and writes the session's rig.toml (bus, key, session
# id); the bridge starts on that rig.toml; once it is ready (its --ready-file, so the controller
# never waits for its heartbeat) the controller runs the session in the foreground, a line per
# task; then the bridge, the logger and the tuner stop and the namespace goes.
#   examples/stage_bridge/run.sh [--netns NAME] [--session DIR] [--no-build] [UP OPTIONS]
#   UP OPTIONS: any of `scripts/rig up`'s, e.g. --tasks 4, --config FILE, --set KEY=VALUE
# The last line sums the session up; exit 0 when it completed with every update applied, 1 if
# not, 2 if it could not start.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${FFRIG_BUILD_DIR:-$root/build}
netns=${FFRIG_NETNS:-ffrig-bridge}
session=""
build_first=1
up_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --netns) netns=$2; shift 2 ;;
    --session) session=$2; shift 2 ;;
    --no-build) build_first=0; shift ;;
    -h | --help) sed -n '2,11p' "$0" | cut -c3-; exit 0 ;;
    *) up_args+=("$1"); shift ;;
  esac
done
[ -n "$session" ] || session=$root/sessions/$(date +%Y%m%d-%H%M%S)-stage-bridge
session=$(realpath -m "$session")
say() { echo "stage-bridge example: $*"; }

if [ "$build_first" = 1 ]; then
  if [ -f "$build/CMakeCache.txt" ]; then
    cmake --build "$build" -j"$(nproc)" --target stage-bridge ffrig-controller ffrig-logger \
      ffrig-tuner ffrig-status ffrig-config >/dev/null
  else
    "$root/scripts/setup.sh"
  fi
fi
bridge=$build/examples/stage-bridge
[ -x "$bridge" ] || { say "no $bridge: build it (cmake --build build --target stage-bridge)" >&2; exit 2; }

# Programs in the rig's namespace, as the calling user (scripts/ffrig_rig/bus.py does the same).
in_ns=(ip netns exec "$netns")
if [ "$(id -u)" -ne 0 ]; then
  in_ns=(sudo "${in_ns[@]}" setpriv --reuid="$(id -u)" --regid="$(id -g)" --init-groups)
fi

bridge_pid="" up=0
stop_all() {
  local rc=$?
  trap - EXIT INT TERM
  if [ -n "$bridge_pid" ]; then
    kill -TERM "$bridge_pid" 2>/dev/null || true
    wait "$bridge_pid" 2>/dev/null || true
  fi
  if [ "$up" = 1 ]; then "$root/scripts/rig" down --netns "$netns" >/dev/null || true; fi
  exit "$rc"
}
trap stop_all EXIT
trap 'exit 130' INT TERM

"$root/scripts/rig" up --no-build --without plant --without controller --netns "$netns" \
  --session "$session" "${up_args[@]}"
up=1
config=$session/rig.toml

# The bridge, on the session's config; ready once its bus is open and its subscription made.
ready=$session/stage-bridge.ready
"${in_ns[@]}" "$bridge" --config "$config" --ready-file "$ready" \
  >"$session/stage-bridge.out" 2>"$session/stage-bridge.err" &
bridge_pid=$!
for _ in $(seq 200); do  # up to 10 s
  [ -f "$ready" ] && break
  kill -0 "$bridge_pid" 2>/dev/null || break
  sleep 0.05
done
if [ ! -f "$ready" ]; then
  say "the bridge did not start; its output:" >&2
  cat "$session/stage-bridge.out" "$session/stage-bridge.err" >&2
  exit 2
fi
head -n1 "$session/stage-bridge.out"

# The controller: the session, in the foreground (its output also in controller.out).
rc=0
"${in_ns[@]}" "$build/bin/ffrig-controller" --config "$config" 2>&1 |
  tee "$session/controller.out" || rc=$?

summary=$session/controller.json
if [ ! -f "$summary" ]; then
  say "the controller wrote no summary (exit $rc); see $session/controller.out" >&2
  exit 1
fi
python3 - "$summary" "$config" "$rc" <<'PY'
import json, sys, tomllib
s = json.load(open(sys.argv[1]))
with open(sys.argv[2], "rb") as f:
    lam = tomllib.load(f).get("noise", {}).get("lambda", float("nan"))
tasks = s["tasks"]
last = tasks[-1] if tasks else {}
ok = int(sys.argv[3]) == 0 and s["complete"] and s["updates_refused"] == 0 and s["updates_applied"] > 0
print(f"stage-bridge example: {'complete' if s['complete'] else 'NOT complete'}: {len(tasks)} tasks, "
      f"{s['updates_applied']} updates applied, {s['updates_refused']} refused; final theta "
      f"{s['final_theta']}; rms(e) of the last task {last.get('error_rms', float('nan')):.3e} m "
      f"(noise lambda {lam:.3e} m); "
      f"session {sys.argv[1].rsplit('/', 1)[0]}")
sys.exit(0 if ok else 1)
PY
