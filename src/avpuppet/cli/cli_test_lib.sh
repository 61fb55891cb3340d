# Sourced by the tests of the binary (cli/cli_*_test.sh, analysis/analyze_cli_test.sh): the
# binary under test, a temporary folder removed on
# exit, pass/fail/expect_error (a test may define its own), require_data and finish.
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
pass() { echo "ok: $1"; }
fail() { echo "FAILED: $1"; failures=$((failures + 1)); }

# expect_error NAME PATTERN CMD...: non-zero exit, exactly one line on stderr matching PATTERN.
expect_error() {
  local name=$1 pattern=$2
  shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [ $rc -eq 0 ]; then fail "$name: exit 0"; return; fi
  if [ "$(wc -l <"$tmp/err")" -ne 1 ]; then fail "$name: stderr is not one line: $(cat "$tmp/err")"; return; fi
  if ! grep -q -- "$pattern" "$tmp/err"; then fail "$name: '$pattern' not in: $(cat "$tmp/err")"; return; fi
  pass "$name (exit $rc: $(cat "$tmp/err"))"
}

# require_data SUBFOLDER: sets $data (../shared/data or $AVP_DATA_DIR). Without SUBFOLDER there,
# the test skips (exit 77: CTest's "Skipped"), or fails where AVP_REQUIRE_DATA=1 (.ci/run).
require_data() {
  data=${AVP_DATA_DIR:-${AVP_SOURCE_DIR:-.}/../shared/data}
  if [ ! -d "$data/$1" ]; then
    if [ "${AVP_REQUIRE_DATA:-0}" = 1 ]; then
      echo "FAILED: $data/$1 not found, and AVP_REQUIRE_DATA=1 says the data must be there"
      exit 1
    fi
    echo "skipping: $data/$1 not found (set AVP_DATA_DIR)"
    exit 77
  fi
}

finish() {
  echo "$failures failed"
  [ "$failures" -eq 0 ]
}
