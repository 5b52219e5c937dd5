#!/usr/bin/env bash
# Prints every test result colcon collected and fails on any failure, error, or on zero tests.
set -eo pipefail
summary=$(colcon test-result --verbose --all 2>&1) || status=$?
echo "$summary"
totals=$(echo "$summary" | grep -E '^Summary: ' | tail -n 1)
tests=$(echo "$totals" | sed -nE 's/^Summary: ([0-9]+) tests.*/\1/p')
if [ -z "$tests" ] || [ "$tests" -eq 0 ]; then
  echo "make test: no test ran" >&2
  exit 1
fi
exit "${status:-0}"
