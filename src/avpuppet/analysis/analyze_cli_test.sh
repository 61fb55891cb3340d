#!/usr/bin/env bash
# End-to-end checks of `avpuppet analyze`: a good answers.csv gives a complete report folder;
# each kind of malformed row makes it exit non-zero with one line on stderr naming the file and
# line, and leaves no report folder (nor a partial one) behind.
# Usage: analyze_cli_test.sh AVPUPPET_BINARY
set -u
. "$(dirname "$0")/../cli/cli_test_lib.sh"

header=participant,group,block,trial,vowel,consonant,item,modality,snr_db,response,correct,rt_ms
# Two participants per group, 2 vowels, 2 modalities, Clear and -6 dB, 3 consonants.
{
  echo "$header"
  echo "h1,human,practice,1,a,b,aba_1,HAV,,b,1,900"
  for p in h1 h2 a1 a2; do
    case $p in h*) g=human mods="HAO HAV" ;; *) g=avatar mods="AAO AAV" ;; esac
    t=0
    for v in a i; do for m in $mods; do for s in "" -6; do for c in b d g; do
      t=$((t + 1))
      r=$c
      if [ -n "$s" ] && [ $(((t + ${#p}) % 3)) -eq 0 ]; then r=d; [ $c = d ] && r=g; fi
      if [ "$p$t" = a15 ]; then echo "$p,$g,1,$t,$v,$c,x,$m,$s,,0,"; continue; fi
      echo "$p,$g,1,$t,$v,$c,x,$m,$s,$r,$([ $r = $c ] && echo 1 || echo 0),$((500 + t * 10))"
    done; done; done; done
  done
} >"$tmp/good.csv"

if "$bin" analyze "$tmp/good.csv" -o "$tmp/report/" >"$tmp/out" 2>"$tmp/err"; then
  n=$(ls "$tmp/report" | wc -l)
  [ "$n" -eq 18 ] && [ -s "$tmp/report/report.md" ] && grep -q "</svg>" "$tmp/report/psychometric.svg" \
    && pass "analyze writes report.md, 11 CSV tables and 6 SVG figures" || fail "report folder: $(ls "$tmp/report")"
  grep -q "1 practice rows ignored, 1 time-outs" "$tmp/out" && pass "practice and time-outs counted" \
    || fail "summary: $(cat "$tmp/out")"
  grep -q "C_RV Clear: undefined: C_A = 1" "$tmp/out" && pass "C_RV undefined at Clear, said so" \
    || fail "C_RV at Clear: $(cat "$tmp/out")"
  ! grep -qiE 'inf|nan' "$tmp/report/visual_contribution.csv" && pass "no inf/nan in C_RV table" \
    || fail "inf/nan: $(cat "$tmp/report/visual_contribution.csv")"
  [ "$(ls "$tmp" | grep -c report)" -eq 1 ] && pass "-o report/: the folder itself, nothing beside it" \
    || fail "beside the report: $(ls "$tmp")"
else
  fail "analyze on a good file: $(cat "$tmp/err")"
fi

# expect_error NAME PATTERN LINE_NO NEW_ROW: the good file with line LINE_NO replaced.
expect_error() {
  local name=$1 pattern=$2 line=$3 row=$4
  awk -v n="$line" -v r="$row" 'NR == n { print r; next } { print }' "$tmp/good.csv" >"$tmp/bad.csv"
  "$bin" analyze "$tmp/bad.csv" -o "$tmp/badreport" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  if [ $rc -eq 0 ]; then fail "$name: exit 0"; return; fi
  if [ "$(wc -l <"$tmp/err")" -ne 1 ]; then fail "$name: stderr is not one line: $(cat "$tmp/err")"; return; fi
  if ! grep -qF -- "$pattern" "$tmp/err"; then fail "$name: '$pattern' not in: $(cat "$tmp/err")"; return; fi
  if ls "$tmp" | grep -q badreport; then fail "$name: left $(ls "$tmp" | grep badreport)"; return; fi
  pass "$name (exit $rc: $(cat "$tmp/err"))"
}
expect_error "unknown modality" "bad.csv:4: unknown modality 'HVA'" 4 "h1,human,1,1,a,b,x,HVA,,b,1,510"
expect_error "correct not 0/1" "bad.csv:4: bad correct '2'" 4 "h1,human,1,1,a,b,x,HAO,,b,2,510"
expect_error "correct against the response" "bad.csv:4: correct is 0 but the response 'b' is the consonant presented 'b'" 4 "h1,human,1,1,a,b,x,HAO,,b,0,510"
expect_error "negative rt" "bad.csv:5: bad rt_ms '-3'" 5 "h1,human,1,2,a,d,x,HAO,,d,1,-3"
expect_error "fractional rt" "bad.csv:5: bad rt_ms '520.5'" 5 "h1,human,1,2,a,d,x,HAO,,d,1,520.5"
expect_error "time-out marked correct" "bad.csv:5: correct is 1 for a time-out" 5 "h1,human,1,2,a,d,x,HAO,,,1,"
expect_error "short row" "bad.csv:6: expected 12 cells, found 11" 6 "h1,human,1,3,a,g,x,HAO,,g,1"
expect_error "unknown response" "bad.csv:6: response 'k' is none of the consonants presented (b, d, g)" 6 "h1,human,1,4,a,g,x,HAO,,k,0,530"
expect_error "missing column" "bad.csv:1: missing column 'rt_ms'" 1 "participant,group,block,trial,vowel,consonant,item,modality,snr_db,response,correct,rt"
mkdir -p "$tmp/used" && touch "$tmp/used/keep"
"$bin" analyze "$tmp/good.csv" -o "$tmp/used" >/dev/null 2>"$tmp/err" && fail "non-empty folder accepted" \
  || { grep -q "already exists and is not empty" "$tmp/err" && [ -e "$tmp/used/keep" ] \
       && pass "non-empty report folder refused" || fail "used folder: $(cat "$tmp/err")"; }

# An unbalanced design: drop one participant's cell -> the group's ANOVA is refused, the rest runs.
grep -v '^h2,human,1,[0-9]*,a,[bdg],x,HAV,-6,' "$tmp/good.csv" >"$tmp/unbalanced.csv"
if "$bin" analyze "$tmp/unbalanced.csv" -o "$tmp/unb" >"$tmp/out" 2>"$tmp/err"; then
  grep -q "ANOVA human: not run: 1 missing cell" "$tmp/out" && grep -q "participant h2 has no trials in HAV /a/ -6 dB" "$tmp/out" \
    && grep -q "^human,,,.*not run: 1 missing cell" "$tmp/unb/anova.csv" && grep -q "^avatar,modality," "$tmp/unb/anova.csv" \
    && pass "missing cell: human ANOVA refused with the reason, avatar analysed" || fail "unbalanced: $(cat "$tmp/out")"
else
  fail "analyze on an unbalanced file: $(cat "$tmp/err")"
fi

# Unequal trial counts: one extra trial in one cell -> reported and refused, unless the flag.
{ cat "$tmp/good.csv"; echo "a2,avatar,1,99,a,b,x,AAV,,b,1,600"; } >"$tmp/unequal.csv"
if "$bin" analyze "$tmp/unequal.csv" -o "$tmp/uneq" >"$tmp/out" 2>"$tmp/err"; then
  grep -q "ANOVA avatar: not run: cells hold 3 to 4 trials" "$tmp/out" && grep -q "^human,modality," "$tmp/uneq/anova.csv" \
    && pass "unequal trial counts: avatar ANOVA refused with the reason" || fail "unequal: $(cat "$tmp/out")"
else
  fail "analyze on unequal counts: $(cat "$tmp/err")"
fi
if "$bin" analyze "$tmp/unequal.csv" -o "$tmp/uneq2" --allow-unequal-trials >"$tmp/out" 2>"$tmp/err"; then
  grep -q "^avatar,modality," "$tmp/uneq2/anova.csv" && grep -q "cells hold different numbers of trials: 3" "$tmp/uneq2/report.md" \
    && pass "--allow-unequal-trials: analysed, and still reported" || fail "allow-unequal: $(cat "$tmp/out")"
else
  fail "analyze --allow-unequal-trials: $(cat "$tmp/err")"
fi

# --glmm: without Rscript, one line saying what to install and no report; with it, the model's
# tables, the trials and the script beside report.md.
PATH=/nonexistent "$bin" analyze "$tmp/good.csv" -o "$tmp/noR" --glmm >"$tmp/out" 2>"$tmp/err"
rc=$?
[ $rc -ne 0 ] && [ "$(wc -l <"$tmp/err")" -eq 1 ] && grep -q "R is not installed (Debian: r-cran-lme4" "$tmp/err" \
  && [ ! -e "$tmp/noR" ] && pass "--glmm without Rscript: exit $rc, $(cat "$tmp/err")" \
  || fail "--glmm without Rscript: exit $rc, $(cat "$tmp/err")"
if "$bin" analyze "$tmp/good.csv" -o "$tmp/glmm" --glmm >"$tmp/out" 2>"$tmp/err"; then
  [ -s "$tmp/glmm/glmm_fixed.csv" ] && [ -s "$tmp/glmm/glmm_trials.csv" ] && [ -s "$tmp/glmm/glmm.R" ] \
    && grep -q "^## Logistic mixed model" "$tmp/glmm/report.md" && grep -q "^(Intercept)," "$tmp/glmm/glmm_fixed.csv" \
    && grep -q "GLMM: correct ~ modality \* snr \* vowel" "$tmp/out" \
    && pass "--glmm: fixed effects, trials and script in the report" || fail "--glmm: $(cat "$tmp/out") $(ls "$tmp/glmm")"
else
  fail "analyze --glmm: $(cat "$tmp/err")"
fi

finish
