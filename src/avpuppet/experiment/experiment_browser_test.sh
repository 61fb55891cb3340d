#!/usr/bin/env bash
# avpuppet experiment end to end: the CLI's errors, then a whole session in headless chromium
# (experiment_browser_test.mjs) on a small manifest of real H.264/AAC videos made with ffmpeg.
# Usage: experiment_browser_test.sh AVPUPPET_BINARY REPO_ROOT
# Fails (never skips) without chromium, ffmpeg or node_modules: all come from scripts/setup.
set -u
bin=$1 root=$2
here=$(cd "$(dirname "$0")" && pwd)
chromium=${AVP_CHROMIUM:-/usr/bin/chromium}

die() { echo "FAILED: $*"; exit 1; }
[ -x "$chromium" ] || die "no chromium at $chromium: run scripts/setup"
command -v ffmpeg >/dev/null || die "no ffmpeg: run scripts/setup"
command -v node >/dev/null || die "no node: install Node.js 20 (see scripts/setup)"
[ -f "$root/node_modules/playwright-core/package.json" ] ||
  die "no $root/node_modules/playwright-core: run scripts/setup (it runs npm ci)"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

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

# 2 vowels x 2 consonants x 1 item x Clear x 4 modalities; one 1 s clip per consonant (a test
# picture and a tone), copied for the others.
mkdir -p "$tmp/stimuli"
for c in b d; do
  freq=$([ $c = b ] && echo 440 || echo 660)
  ffmpeg -loglevel error -y -f lavfi -i testsrc=size=160x120:rate=25 \
    -f lavfi -i "sine=frequency=$freq" -t 1 -c:v libx264 -pix_fmt yuv420p -c:a aac \
    "$tmp/$c.mp4" || die "ffmpeg failed"
done
echo "file,item,consonant,vowel,modality,snr_db,speaker" >"$tmp/stimuli/manifest.csv"
for v in a i; do
  for c in b d; do
    for m in HAO HAV AAO AAV; do
      cp "$tmp/$c.mp4" "$tmp/stimuli/$v$c${v}_$m.mp4"
      echo "$v$c${v}_$m.mp4,$v$c${v}_1,$c,$v,$m,,s1" >>"$tmp/stimuli/manifest.csv"
    done
  done
done

sed 's/^aba_HAO.mp4/missing.mp4/' "$tmp/stimuli/manifest.csv" >"$tmp/stimuli/broken.csv"
expect_error "manifest naming a missing video" "broken.csv:2: no such file" \
  "$bin" experiment serve --manifest "$tmp/stimuli/broken.csv" --db "$tmp/x.sqlite" --port 0
expect_error "bad group" "modality must be HAO, HAV, AAO or AAV, not 'XYZ'" \
  "$bin" experiment serve --manifest "$tmp/stimuli/manifest.csv" --db "$tmp/x.sqlite" --port 0 \
  --group "all=HAV,XYZ"
expect_error "short admin token" "at least 16 characters" \
  "$bin" experiment serve --manifest "$tmp/stimuli/manifest.csv" --db "$tmp/x.sqlite" --port 0 \
  --admin-token short
expect_error "export of no database" "no such database" \
  "$bin" experiment export --db "$tmp/none.sqlite" -o "$tmp/a.csv"

# The researcher's texts, in German: the consent page in HTML, the instructions in Markdown.
printf '<h1>Einverständniserklärung</h1>\n<p>Ich nehme freiwillig teil.</p>\n' >"$tmp/consent.html"
printf '# Anleitung\n\nBitte setzen Sie **Kopfhörer** auf.\n' >"$tmp/instructions.md"
printf 'plain text\n' >"$tmp/consent.txt"
printf '{"language": "de", "tone": "Ton {n}", "practice_title": "Übung", "continue": "Weiter"}\n' >"$tmp/words.json"
printf '{"tone": "Ton {m}"}\n' >"$tmp/bad-words.json"
expect_error "a page word with an unknown placeholder" "page word 'tone' has no {m}" \
  "$bin" experiment serve --manifest "$tmp/stimuli/manifest.csv" --db "$tmp/x.sqlite" --port 0 \
  --page-words "$tmp/bad-words.json"
expect_error "consent in an unknown format" "Markdown (.md) or HTML (.html)" \
  "$bin" experiment serve --manifest "$tmp/stimuli/manifest.csv" --db "$tmp/x.sqlite" --port 0 \
  --consent "$tmp/consent.txt"
expect_error "bad headphone rule" "headphone-check" \
  "$bin" experiment serve --manifest "$tmp/stimuli/manifest.csv" --db "$tmp/x.sqlite" --port 0 \
  --headphone-check maybe
expect_error "fewer keys than buttons" "only 1 response keys" \
  "$bin" experiment serve --manifest "$tmp/stimuli/manifest.csv" --db "$tmp/x.sqlite" --port 0 \
  --keys b

AVP_CHROMIUM=$chromium node "$here/experiment_browser_test.mjs" "$bin" \
  "$tmp/stimuli/manifest.csv" "$tmp/consent.html" "$tmp/instructions.md" "$tmp/words.json" "$tmp" ||
  die "browser test"

expect_error "restart with other settings" "other settings" \
  "$bin" experiment serve --manifest "$tmp/stimuli/manifest.csv" --db "$tmp/results.sqlite" \
  --port 0 --practice 2 --repetitions 2 --time-limit 2
expect_error "restart with another headphone rule" "other settings" \
  "$bin" experiment serve --manifest "$tmp/stimuli/manifest.csv" --db "$tmp/results.sqlite" \
  --port 0 --practice 2 --repetitions 1 --time-limit 6 --headphone-check flag
"$bin" experiment status --db "$tmp/results.sqlite" >"$tmp/status" || die "status failed"
grep -q "^2 participants, 1 finished, 1 excluded by the headphone screening$" "$tmp/status" ||
  die "status: $(cat "$tmp/status")"
grep -Eq "^browser-1 +(human|avatar) +10/10 +1  passed 5/6 " "$tmp/status" ||
  die "status: $(cat "$tmp/status")"
grep -Eq "^browser-2 +(human|avatar) +0/10 +0  failed 0/6 " "$tmp/status" ||
  die "status: $(cat "$tmp/status")"
echo "ok: status"
echo "experiment_browser_test: all passed"
