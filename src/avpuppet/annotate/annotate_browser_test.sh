#!/usr/bin/env bash
# avpuppet annotate end to end: the CLI's errors, then each page in headless chromium - the
# labelling page on a selection folder (annotate_browser_test.mjs), the landmark correction page
# on a review folder (landmark_browser_test.mjs) - each followed by a clean stop on SIGTERM.
# Usage: annotate_browser_test.sh AVPUPPET_BINARY ANNOTATE_FIXTURE_BINARY REPO_ROOT
# Fails (never skips) without chromium or node_modules: both come from scripts/setup.
set -u
bin=$1 fixture=$2 root=$3
here=$(cd "$(dirname "$0")" && pwd)
chromium=${AVP_CHROMIUM:-/usr/bin/chromium}

die() { echo "FAILED: $*"; exit 1; }
[ -x "$chromium" ] || die "no chromium at $chromium: run scripts/setup"
command -v node >/dev/null || die "no node: install Node.js 20 (see scripts/setup)"
[ -f "$root/node_modules/playwright-core/package.json" ] ||
  die "no $root/node_modules/playwright-core: run scripts/setup (it runs npm ci)"

tmp=$(mktemp -d)
server_pid=
cleanup() {
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT

# expect_error NAME PATTERN CMD...: non-zero exit, exactly one line on stderr matching PATTERN.
expect_error() {
  local name=$1 pattern=$2
  shift 2
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  [ $rc -ne 0 ] || die "$name: exit 0"
  [ "$(wc -l <"$tmp/err")" -eq 1 ] || die "$name: stderr is not one line: $(cat "$tmp/err")"
  grep -q -- "$pattern" "$tmp/err" || die "$name: '$pattern' not in: $(cat "$tmp/err")"
  echo "ok: $name (exit $rc: $(cat "$tmp/err"))"
}

"$fixture" "$tmp/selection" || die "annotate_fixture failed"

mkdir "$tmp/empty"
expect_error "folder without selection.json" "no selection.json" "$bin" annotate "$tmp/empty" --port 0
cp -r "$tmp/selection" "$tmp/other"
sed -i 's/"selection": "[^"]*"/"selection": "0123456789abcdef"/' "$tmp/other/annotations.json"
expect_error "annotations of another selection" "another selection" "$bin" annotate "$tmp/other" --port 0

# serve DIR: starts `avpuppet annotate DIR` on a free port and sets $url.
serve() {
  local dir=$1
  "$bin" annotate "$dir" --port 0 >"$tmp/server.out" 2>"$tmp/server.err" &
  server_pid=$!
  url=
  for _ in $(seq 1 200); do
    url=$(grep -o 'http://127\.0\.0\.1:[0-9]*/' "$tmp/server.out" 2>/dev/null | head -n 1)
    [ -n "$url" ] && break
    kill -0 "$server_pid" 2>/dev/null || die "the server exited: $(cat "$tmp/server.err")"
    sleep 0.05
  done
  [ -n "$url" ] || die "no 'serving ... at URL' line from the server: $(cat "$tmp/server.out")"
  grep -q "^annotate: serving $dir at $url (Ctrl-C to stop)\$" "$tmp/server.out" ||
    die "unexpected first line: $(cat "$tmp/server.out")"
  echo "ok: serving $dir at $url"
}

# stop SUMMARY: SIGTERM, a zero exit and the stop line "annotate: stopped; SUMMARY".
stop() {
  kill -TERM "$server_pid"
  wait "$server_pid"
  local rc=$?
  server_pid=
  [ $rc -eq 0 ] || die "the server exited with $rc after SIGTERM: $(cat "$tmp/server.err")"
  grep -qF "annotate: stopped; $1" "$tmp/server.err" ||
    die "no stop summary '$1': $(cat "$tmp/server.err")"
  echo "ok: stopped cleanly on SIGTERM"
}

serve "$tmp/selection"
AVP_CHROMIUM=$chromium node "$here/annotate_browser_test.mjs" "$url" "$tmp/selection" ||
  die "browser test (server stderr: $(cat "$tmp/server.err"))"
stop "3 of 4 items labelled by a person"

"$fixture" --landmarks "$tmp/review" || die "annotate_fixture --landmarks failed"
cp -r "$tmp/review" "$tmp/other-review"
echo '{"format": "avpuppet-landmark-corrections", "version": 1, "review": "0123456789abcdef", "items": {}}' \
  >"$tmp/other-review/landmark_corrections.json"
expect_error "corrections of another review" "another review" "$bin" annotate "$tmp/other-review" --port 0
serve "$tmp/review"
AVP_CHROMIUM=$chromium node "$here/landmark_browser_test.mjs" "$url" "$tmp/review" ||
  die "landmark browser test (server stderr: $(cat "$tmp/server.err"))"
stop "3 of 3 frames reviewed (0 corrected, 2 accepted, 1 rejected)"
