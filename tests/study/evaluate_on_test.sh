#!/usr/bin/env bash
# ffrig-study --evaluate-on end to end: flexibility.csv with every method, reference and task
# count, the report section and the terminal table; the study's own outputs are those of the
# same run without it; a missing reference file is refused before anything runs.
#   evaluate_on_test.sh FFRIG_STUDY REFERENCES_DIR
set -euo pipefail
bin=$1
refs=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
common=(--realizations 2 --tasks 2 --no-plots --threads 1)
"$bin" "${common[@]}" --out "$out/plain" >/dev/null
"$bin" "${common[@]}" --out "$out/flex" --evaluate-realizations 1 \
  --evaluate-on "$refs/B_short_slow.toml,$refs/C_sequence.toml" >"$out/stdout"
# Header + 7 methods (prop, 3 norm-optimal, 3 basis-function) x 3 references x tasks 0..2.
rows=$(wc -l <"$out/flex/flexibility.csv")
[ "$rows" -eq $((1 + 7 * 3 * 3)) ] || { echo "flexibility.csv has $rows lines"; exit 1; }
grep -q '^## Task flexibility, against ILC' "$out/flex/report.md"
grep -q '^flexibility: rms e_r' "$out/stdout"
for f in theta.csv worst_case.csv summary.json reference.csv config.toml; do
  cmp "$out/plain/$f" "$out/flex/$f"
done
# report.md: the plain report, then the section appended.
head -c "$(stat -c %s "$out/plain/report.md")" "$out/flex/report.md" | cmp - "$out/plain/report.md"
if "$bin" "${common[@]}" --out "$out/bad" --evaluate-on /nonexistent.toml 2>/dev/null; then
  echo "a missing reference file was accepted"
  exit 1
fi
[ ! -e "$out/bad" ] || { echo "outputs written despite a missing reference file"; exit 1; }
echo "evaluate_on_test: ok"
