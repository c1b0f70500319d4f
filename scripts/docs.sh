#!/usr/bin/env bash
# Writes every console transcript, program-printed table and measured figure the docs show, from
# real runs of the programs, into docs/generated/ (the pages include them with --8<--), and the
# figures the pages show into docs/img/. Never paste output into a page: run this.
#   scripts/docs.sh                  every default job (below), about two minutes
#   scripts/docs.sh demo channels    only these jobs
#   scripts/docs.sh perf             the performance figures (minutes; not a default job)
#   scripts/docs.sh --out DIR ...    write the transcripts into DIR instead, and no figures, no
#                                    README (the transcript test compares DIR with docs/generated)
# Jobs: channels schemas feedback keys demo own_stage refused config_errors study own_study
#       flexibility two_mass gantry; perf (= perf_study perf_rig perf_auth perf_view
#       perf_sweep), gantry_rig, rational_study, mimo_study and sweep only when named
# Needs a built tree (scripts/setup.sh). The rig's jobs run in network namespace $FFRIG_NETNS
# (default ffrig). In the transcripts the scratch folder is written as /home/me and paths in the
# checkout relative to it (sessions/...), as from a clone in your home.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
OUT=docs/generated
FIGURES=1
DEFAULT_JOBS=(channels schemas feedback keys demo own_stage refused config_errors study own_study
              flexibility two_mass gantry)
usage() { sed -n '2,12s/^# \{0,1\}//p' "$0"; }
jobs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT=$2; FIGURES=0; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) jobs+=("$1"); shift ;;
  esac
done
[ ${#jobs[@]} -eq 0 ] && jobs=("${DEFAULT_JOBS[@]}")
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
for p in ffrig-status ffrig-config ffrig-study; do
  [ -x build/bin/$p ] || { echo "docs: build/bin/$p is missing: run scripts/setup.sh" >&2; exit 1; }
done

# The commands run in a scratch folder that holds the checkout's folders the docs' commands name
# (build/bin/..., config/, examples/, study/references/), so that they run as the docs write them.
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
for d in build scripts config examples study; do ln -s "$ROOT/$d" "$WORK/$d"; done
export FFRIG_NETNS=${FFRIG_NETNS:-ffrig}
# The bus key in the scratch folder: the demo job shows a first run, which creates it; the other
# jobs find it there.
export FFRIG_KEY_FILE=$WORK/.config/ffrig/bus.key
key() { [ -f "$FFRIG_KEY_FILE" ] || { mkdir -p "$(dirname "$FFRIG_KEY_FILE")" && build/bin/ffrig-key new "$FFRIG_KEY_FILE" >/dev/null; }; }

# What a command printed (stdout and stderr, as a console shows them), with the scratch folder
# written as /home/me; its exit code is not ours to judge (some jobs show refusals).
capture() {  # file command...
  local file=$1
  shift
  (cd "$WORK" && "$@" 2>&1 || true) | sed -e "s|$WORK|/home/me|g" -e "s|$ROOT/||g" >"$OUT/$file"
  echo "docs: wrote $OUT/$file ($(wc -l <"$OUT/$file") lines)"
}
# The session folder a demo transcript names in its first line ("session sessions/...").
session_of() { sed -n 's/^rig: .*; session \(.*\)$/\1/p' "$OUT/$1" | head -n 1; }
figure() {  # from to: copy a figure a page shows (not with --out)
  [ "$FIGURES" = 1 ] && [ -f "$1" ] && cp "$1" "docs/img/$2" && echo "docs: wrote docs/img/$2"
  return 0
}
demo() { key && scripts/rig demo --no-build "$@"; }

# Replaces what README.md holds between the markers BEGIN and END (Python string escapes, e.g.
# \n) by the text of FILE: the README shows a few of the generated outputs, never typed in.
into_readme() {  # file begin end
  python3 - "$@" <<'EOF'
import sys
path, begin, end = sys.argv[1], *(m.encode().decode("unicode_escape") for m in sys.argv[2:4])
readme = open("README.md").read()
a = readme.index(begin) + len(begin)
b = readme.index(end, a)
open("README.md", "w").write(readme[:a] + open(path).read() + readme[b:])
print(f"docs: wrote {path.split('/')[-1]} into README.md")
EOF
}
job_channels() {  # the channel table (docs/rig/channels.md; ChannelTable.DocsHoldTheProgramsTable)
  build/bin/ffrig-status --channels >"$OUT/channels.txt"
  echo "docs: wrote $OUT/channels.txt"
}
job_schemas() {  # the reference of the session's JSON files (docs/rig/files.md), from schemas/
  scripts/schema_reference.py index controller session >"$OUT/schemas.md"
  echo "docs: wrote $OUT/schemas.md"
}
job_feedback() { capture feedback.txt build/bin/ffrig-config --feedback; }
# The reference of the config's keys (docs/configuration.md), from the loader's key table.
job_keys() { capture config_keys.md build/bin/ffrig-config --keys; }
job_demo() {
  rm -f "$FFRIG_KEY_FILE"
  capture demo.txt scripts/rig demo --no-build
  local s
  s=$(session_of demo.txt)
  figure "$ROOT/$s/theta.png" session-theta.png
  # README.md shows the same transcript, between its markers
  [ "$FIGURES" = 1 ] && into_readme "$OUT/demo.txt" \
    '<!-- the transcript: docs/generated/demo.txt, copied here by scripts/docs.sh -->
```
' \
    '```
<!-- end of the transcript -->'
  return 0
}
job_own_stage() { capture own_stage_demo.txt demo --config examples/own_stage/stage.toml --tasks 3; }
job_refused() {  # a basis function that excites nothing: every update refused
  capture own_stage_refused.txt demo --config examples/own_stage/stage.toml --tasks 2 \
    --set 'basis.functions=[{name="v", difference=1}, {name="a", difference=2}, {name="w", coefficients=[0.0]}]'
}
job_config_errors() {  # three mistakes in a copy of the own stage's config, as the user sees them
  sed 's/^v_max = /vmax = /' examples/own_stage/stage.toml >"$WORK/my_stage.toml"
  sed 's/^num = \[0.0, 878378.5224813683, -1731679.1983034026, 853443.1065845719\]/num = [0.0, -878378.5224813683, 1731679.1983034026, -853443.1065845719]/' \
    examples/own_stage/stage.toml >"$WORK/my_stage_sign.toml"
  cp examples/own_stage/stage.toml "$WORK/my_stage_theta.toml"
  {
    for args in "--config my_stage.toml" "--config my_stage_sign.toml" \
                "--config my_stage_theta.toml --set tuning.theta_init=[1.0]"; do
      echo "\$ scripts/rig demo $args"
      # shellcheck disable=SC2086
      (set -f; key; cd "$WORK" && scripts/rig demo --no-build $args 2>&1 || true)
    done
  } | sed -e "s|$WORK|/home/me|g" -e "s|$ROOT/||g" >"$OUT/config_errors.txt"
  echo "docs: wrote $OUT/config_errors.txt"
}
job_study() {
  capture study.txt build/bin/ffrig-study --out study-out
  # Its report.md (Table I, bias and coverage, the stop rule), headings one level down for the
  # page that includes it (two levels down), without its figure links (the page shows Fig. 4).
  sed -e '/^#* Figures$/,$d' -e 's/^#/###/' -e "s|$WORK|/home/me|g" -e "s|$ROOT/||g" "$WORK/study-out/report.md" >"$OUT/study_report.txt"
  echo "docs: wrote $OUT/study_report.txt"
  figure "$WORK/study-out/fig4_theta.png" study_fig4_theta.png
}
job_own_study() {
  capture own_stage_study.txt build/bin/ffrig-study --config examples/own_stage/stage.toml \
    --methods prop,m1 --realizations 20 --tasks 3 --no-plots --out own-study
}
job_flexibility() {
  capture flexibility.txt build/bin/ffrig-study --out flex-out --evaluate-on \
    study/references/B_short_slow.toml,study/references/C_sequence.toml,study/references/D_aggressive.toml
  figure "$WORK/flex-out/flexibility.png" flexibility.png
}
job_two_mass() {  # the two-mass walk-through: the polynomial basis measured, the advice it prints
  capture two_mass_polynomial.md examples/two_mass/measure.py --config examples/two_mass/stage.toml \
    --lambda 2e-8 --set 'basis.denominator=[]' --set 'plant.theta0=[5.0, 0.0, 0.0]' \
    --set 'tuning.theta_init=[4.0, 0.0, 0.0]' --set 'limits.min_step=[0.5, 1e-4, 1e-5]' \
    --set 'plant.form="custom"' \
    --set 'plant.num=[2.0229883137095024e-08, -3.8867972982164566e-08, 1.932470784273756e-08]' \
    --set 'plant.den=[1.0, -3.8726565366379617, 5.6728990497273255, -3.7278284895407676, 0.927585976451403]'
  capture two_mass_rational.md examples/two_mass/measure.py --config examples/two_mass/stage.toml \
    --lambda 2e-8
  capture two_mass_rig_stage_polynomial.md examples/two_mass/measure.py --config \
    "$ROOT/tests/two_mass/rig_stage.toml" --lambda 3e-8 --methods prop,m1,opt \
    --set 'basis.denominator=[]' --set 'plant.theta0=[12.0, 0.0, 0.0]' \
    --set 'tuning.theta_init=[10.0, 0.0, 0.0]' --set 'limits.min_step=[1.0, 1e-3, 1e-4]'
  capture two_mass_rig_stage_rational.md examples/two_mass/measure.py --config \
    "$ROOT/tests/two_mass/rig_stage.toml" --lambda 3e-8 --methods prop,m1,opt
  capture two_mass_advice.txt build/bin/ffrig-session --config examples/two_mass/issue25_stage.toml \
    --method prop --tasks 1
  capture two_mass_advice_aj.txt build/bin/ffrig-session --config examples/two_mass/issue25_stage.toml \
    --method prop --tasks 1 --set 'basis.functions=[{name="a", difference=2}, {name="j", difference=3}]' \
    --set 'plant.theta0=[22.0, 0.0]' --set 'tuning.theta_init=[20.0, 0.0]' --set 'limits.min_step=[1.0, 1e-4]'
}
# docs/multi-axis.md: the H-drive in-process (three tasks), the whole session's last lines with
# and without the coupling entries, and on the rig.
job_gantry() {
  capture gantry_session.txt build/bin/ffrig-session --config examples/gantry/gantry.toml --tasks 3
  capture gantry_coupled_end.txt sh -c \
    'build/bin/ffrig-session --config examples/gantry/gantry.toml | tail -n 2'
  capture gantry_uncoupled_end.txt sh -c \
    'build/bin/ffrig-session --config examples/gantry/gantry.toml --set tuning.coupling=false | tail -n 2'
  capture gantry_three_axes_end.txt sh -c \
    "build/bin/ffrig-session --config $ROOT/tests/gantry/gantry3.toml | tail -n 2"
  capture gantry_demo.txt demo --config examples/gantry/gantry.toml
}
# docs/multi-axis.md: a rig up on the gantry (realtime, 16 tasks of 1.5 s) and what status (while
# the session runs and after it), spy (axis y's bus; the stage answers on axis 0's), report and
# replay (a one-axis log refused) print about it, then a demo with `--tuner live`. Not a default
# job: about a minute, and a realtime session's counts (heartbeats, late ticks) vary from run to
# run; the θ sequence does not (the realtime clock gives lockstep's bits).
job_gantry_rig() {
  key
  local ns="$FFRIG_NETNS-gantry" s="$WORK/sessions/gantry-rig"
  rig() { (cd "$WORK" && scripts/rig "$@"); }
  rig down --netns "$ns" >/dev/null 2>&1 || true
  rig up --no-build --netns "$ns" --config examples/gantry/gantry.toml --tasks 16 --realtime \
    --session "$s" >/dev/null
  # up to 2 minutes for each state the transcripts show; a rig that gets there later is broken
  within() {  # description condition (a sh expression)
    local end=$((SECONDS + 120))
    until sh -c "$2"; do
      [ $SECONDS -lt $end ] && sleep 0.2 && continue
      echo "docs: the gantry rig never got to $1 ($s)" >&2
      rig down --netns "$ns" >/dev/null 2>&1 || true
      return 1
    done
  }
  within "task 1" "[ -f '$s/x/task_0000.lcmlog' ] && [ -f '$s/y/task_0000.lcmlog' ]"
  capture gantry_rig_status_running.txt sh -c "scripts/rig status --netns $ns | grep -E '^(plant|tuner|axis)[: ]'"
  capture gantry_rig_spy.txt scripts/rig spy --netns "$ns" --axis y --check 8
  capture gantry_rig_spy_stage.txt scripts/rig spy --netns "$ns" --axis x --channel FFRIG_STAGE_Y --check 2
  within "the session's end" "grep -qs '\"finished\": true' '$s/controller_x.json' &&
    grep -qs '\"finished\": true' '$s/controller_y.json'"
  capture gantry_rig_status_after.txt sh -c "scripts/rig status --netns $ns | grep -E '^axis [a-z]+:'"
  capture gantry_rig_replay_refused.txt scripts/rig replay --netns "$ns" "$s/x/task_0000.lcmlog"
  rig down --netns "$ns" >/dev/null
  capture gantry_rig_report.txt scripts/rig report "$s"
  capture gantry_tuner_live.txt demo --config examples/gantry/gantry.toml --tuner live
}
# docs/rational.md: the rational basis's coverage and Table I on the example at m = 1000 (about
# 8 minutes on two loaded cores: not a default job), and docs/two-mass.md's |Cff| figure.
job_rational_study() {
  { stamp; (cd "$WORK" && build/bin/ffrig-study --config examples/two_mass/stage.toml \
    --realizations 1000 --out rational-study 2>&1 || true); after; } |
    sed -e "s|$WORK|/home/me|g" -e "s|$ROOT/||g" >"$OUT/rational_study.txt"
  echo "docs: wrote $OUT/rational_study.txt"
  scripts/rational_coverage.py "$WORK/rational-study" >"$OUT/rational_coverage.md"
  echo "docs: wrote $OUT/rational_coverage.md"
  figure "$WORK/rational-study/cff_response.png" two_mass_cff_response.png
}
# docs/multi-axis.md: the study of examples/gantry/gantry.toml at m = 1000 (every instrument, the
# coverage of every update of every entry; minutes: not a default job), timed, its coverage
# table from report.md.
job_mimo_study() {
  { stamp; (cd "$WORK" && /usr/bin/time -f '# wall %e s, user %U s, system %S s' \
    build/bin/ffrig-study --config examples/gantry/gantry.toml --realizations 1000 --tasks 3 \
    --threads 2 --out mimo-study 2>&1 || true); after; } |
    sed -e "s|$WORK|/home/me|g" -e "s|$ROOT/||g" >"$OUT/mimo_study.txt"
  echo "docs: wrote $OUT/mimo_study.txt"
  sed -n '/^## Coverage/,/^## Table I/{/^## Table I/d;p}' "$WORK/mimo-study/report.md" \
    >"$OUT/mimo_coverage.md"
  echo "docs: wrote $OUT/mimo_coverage.md"
  figure "$WORK/mimo-study/fig4_theta.png" gantry_fig4_theta.png
}
# docs/sweep.md: a sweep of the noise level (4 cells x every instrument, m = 200, 2 local
# workers; a minute or two: not a default job), its table condensed and its figure.
job_sweep() {
  export PYTHONPATH="$ROOT/build/lib/python3/dist-packages" MPLBACKEND=Agg
  { stamp; build/bin/ffrig-sweep --grid noise.lambda=1e-8,2.5e-8,5e-8,1e-7 --realizations 200 \
    --workers 2 --out "$WORK/sweep-lambda" 2>&1
    /usr/bin/python3 scripts/sweep_table.py "$WORK/sweep-lambda/results.csv" noise.lambda; after; } |
    sed -e "s|$WORK|/home/me|g" -e "s|$ROOT/||g" >"$OUT/sweep_lambda.txt"
  echo "docs: wrote $OUT/sweep_lambda.txt"
  figure "$WORK/sweep-lambda/fig_noise.lambda.png" sweep_lambda.png
}
# docs/performance.md: each file says when, on how many cores and at which load it ran.
stamp() { echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores, load average before: $(cut -d' ' -f1-3 /proc/loadavg)"; }
after() { echo "# load average after: $(cut -d' ' -f1-3 /proc/loadavg)"; }
job_perf_study() {
  mkdir -p "$OUT/perf"
  { stamp; BUILD=0 REPEAT=${REPEAT:-5} scripts/bench_study.sh 2>&1; after; } >"$OUT/perf/bench_study.txt"
  echo "docs: wrote $OUT/perf/bench_study.txt"
}
job_perf_rig() {
  mkdir -p "$OUT/perf"
  { stamp; scripts/bench_rig.sh 3 2>&1; after; } >"$OUT/perf/bench_rig.txt"
  echo "docs: wrote $OUT/perf/bench_rig.txt"
}
job_perf_auth() {
  mkdir -p "$OUT/perf"
  # (its table is coloured whatever the flags: the escapes are taken out)
  { stamp; build/bin/ffrig-bench-auth 2>&1 | sed 's/\x1b\[[0-9;]*m//g'; after; } >"$OUT/perf/bench_auth.txt"
  echo "docs: wrote $OUT/perf/bench_auth.txt"
}
job_perf_view() {  # ffrig-view's cost (docs/rig/view.md), and its last line into README.md
  mkdir -p "$OUT/perf"
  # Debian's python3, with Debian's selenium (a python3 earlier on PATH may lack it)
  { stamp; /usr/bin/python3 bench/view_bench.py 3 2>&1; after; } >"$OUT/perf/view_bench.txt"
  echo "docs: wrote $OUT/perf/view_bench.txt"
  [ "$FIGURES" = 1 ] || return 0
  grep '^ffrig-view: CPU' "$OUT/perf/view_bench.txt" | tail -n 1 >"$WORK/view_cost.txt"
  into_readme "$WORK/view_cost.txt" \
    "<!-- ffrig-view's cost: docs/generated/perf/view_bench.txt, copied by scripts/docs.sh -->\n" \
    "<!-- end of ffrig-view's cost -->"
}
job_perf_sweep() {  # the sweep engine's cost per cell, 1 -> 2 workers (docs/sweep.md)
  mkdir -p "$OUT/perf"
  { stamp; PYTHONPATH="$ROOT/build/lib/python3/dist-packages" /usr/bin/python3 bench/sweep_bench.py 3 2>&1
    after; } >"$OUT/perf/sweep_bench.txt"
  echo "docs: wrote $OUT/perf/sweep_bench.txt"
}
job_perf() { job_perf_study; job_perf_rig; job_perf_auth; job_perf_view; job_perf_sweep; }

for j in "${jobs[@]}"; do
  if ! declare -F "job_$j" >/dev/null; then
    echo "docs: no job '$j' (jobs: ${DEFAULT_JOBS[*]} perf perf_study perf_rig perf_auth perf_view perf_sweep gantry_rig rational_study mimo_study sweep)" >&2
    exit 2
  fi
  "job_$j"
done
