#!/usr/bin/env bash
# expect.sh EXIT_CODE REGEX -- COMMAND...: runs COMMAND and passes when it exits with EXIT_CODE and its
# combined output matches the extended REGEX. CLI tests state both what a user sees and what a farm
# wrapper branches on.
set -u
want=$1 pattern=$2
shift 2
[ "$1" = "--" ] && shift
output=$("$@" 2>&1)
code=$?
printf '%s\n' "$output"
if [ "$code" -ne "$want" ]; then
  echo "expect.sh: exit code $code, expected $want" >&2
  exit 1
fi
if ! printf '%s\n' "$output" | grep -Eq -- "$pattern"; then
  echo "expect.sh: output does not match /$pattern/" >&2
  exit 1
fi
