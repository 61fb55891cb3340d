// Whole sessions of the experiment in a real headless browser: Debian's chromium, driven by
// playwright-core (never a downloaded browser). Run by experiment_browser_test.sh, which makes
// a small manifest of real H.264/AAC videos and the researcher's texts:
//
//   node experiment_browser_test.mjs AVPUPPET MANIFEST CONSENT INSTRUCTIONS WORDS DIR
//
// On a server with --headphone-check exclude, --consent and --instructions:
// - a browser that cannot play H.264/AAC is refused with a message;
// - a participant who declines the consent is not registered;
// - browser-1 agrees, reads the instructions, calibrates, passes the headphone screening with
//   5 of 6 right (the tones are read from the trial's WAV: the test knows the target) across a
//   reload, then answers by clicking and by key, lets one trial time out,
//   reloads mid-block, answers while the server is killed with SIGKILL and restarted on the
//   same port and database, and finishes;
// - browser-2 picks the antiphase tone every time (what a loudspeaker listener hears as the
//   quietest), fails and is excluded.
// On a second server with --headphone-check flag and some page words in German (--page-words),
// browser-3 fails and goes on to the practice.
// Then both databases are exported and every row checked against what was answered.
import assert from 'node:assert/strict';
import {spawn, execFileSync} from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

import {chromium} from 'playwright-core';

const CHROMIUM = process.env.AVP_CHROMIUM || '/usr/bin/chromium';
const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
];
const ADMIN = 'browser-test-admin-token';
// Long enough for every answered trial on a busy 2-core machine (CI runs the sanitizer build
// beside this test): at 2 s the server's kill and restart, or a slow page, let a trial time out
// before its click (CI, 2026-12-24).
const TIME_LIMIT_S = 6;
// Waits for a page to get somewhere; the screening's sounds alone last 4 s a trial.
const STEP_TIMEOUT_MS = 60000;
const [bin, manifest, consent, instructions, words, dir] = process.argv.slice(2);
if (!dir) {
  console.error('usage: node experiment_browser_test.mjs AVPUPPET MANIFEST CONSENT INSTRUCTIONS ' +
                'WORDS DIR');
  process.exit(2);
}
const mainDb = path.join(dir, 'results.sqlite'), flagDb = path.join(dir, 'flag.sqlite');

function step(text) { console.log(`experiment_browser_test: ${text}`); }

const servers = new Set();
// However this script ends (a failed assertion too), no server outlives it.
process.on('exit', () => { for (const s of servers) if (s.child.exitCode === null) s.child.kill('SIGKILL'); });

// Starts the server; resolves with {child, url, port} once it prints its URL.
function startServer(port, db, args) {
  const child = spawn(bin, ['experiment', 'serve', '--manifest', manifest, '--db', db,
                            '--port', String(port), '--admin-token', ADMIN,
                            '--repetitions', '1', '--time-limit', String(TIME_LIMIT_S), ...args],
                      {stdio: ['ignore', 'pipe', 'pipe']});
  let out = '', err = '';
  child.stderr.on('data', (d) => { err += d; });
  return new Promise((resolve, reject) => {
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/serving \d+ stimuli at (http:\/\/127\.0\.0\.1:(\d+)\/)/);
      if (m && out.includes('admin token ' + ADMIN)) {
        const server = {child, url: m[1], port: Number(m[2]), args, db};
        servers.add(server);
        resolve(server);
      }
    });
    child.on('exit', (code) => reject(new Error(`server exited (${code}): ${out} ${err}`)));
  });
}

function killServer(server) {
  servers.delete(server);
  return new Promise((resolve) => {
    server.child.removeAllListeners('exit');
    server.child.on('exit', (code, signal) => resolve(signal));
    server.child.kill('SIGKILL');
  });
}

async function admin(server, route) {
  const response = await fetch(new URL(route, server.url), {headers: {Authorization: `Bearer ${ADMIN}`}});
  assert.equal(response.status, 200);
  return response;
}

// A screening trial's WAV (16-bit PCM stereo) -> the positions (1..3) of its quietest in-phase
// tone (the target) and of its antiphase tone: tones are the runs of sound between silences.
function readScreeningWav(buffer) {
  assert.equal(buffer.toString('ascii', 0, 4), 'RIFF');
  assert.equal(buffer.readUInt16LE(22), 2, 'stereo');
  const frames = (buffer.length - 44) / 4;
  const tones = [];
  let current = null, silent = 0;
  for (let i = 0; i < frames; ++i) {
    const l = buffer.readInt16LE(44 + 4 * i), r = buffer.readInt16LE(46 + 4 * i);
    if (l !== 0 || r !== 0) {
      if (!current) tones.push(current = {energy: 0, lr: 0, frames: 0});
      current.energy += l * l;
      current.lr += l * r;
      ++current.frames;
      silent = 0;
    } else if (current && ++silent > 1000) {
      current = null;
    }
  }
  assert.equal(tones.length, 3, 'three tones');
  const antiphase = tones.findIndex((t) => t.lr < 0) + 1;
  assert.ok(antiphase > 0, 'one tone in antiphase');
  assert.equal(tones.filter((t) => t.lr < 0).length, 1);
  let quiet = 0;
  tones.forEach((t, i) => {
    if (t.lr > 0 && (!quiet || t.energy < tones[quiet - 1].energy)) quiet = i + 1;
  });
  const rms = tones.map((t) => Math.sqrt(t.energy / t.frames));
  const others = rms.filter((_, i) => i + 1 !== quiet);
  assert.ok(Math.abs(20 * Math.log10(rms[quiet - 1] / others[0]) + 6) < 0.5, 'target 6 dB down');
  assert.ok(Math.abs(others[0] - others[1]) / others[0] < 0.01, 'the other two alike');
  return {quiet, antiphase};
}

const browser = await chromium.launch({executablePath: CHROMIUM, args: CHROMIUM_ARGS});

// A page in its own browser context (its own localStorage: its own participant).
async function openPage(url, init) {
  const context = await browser.newContext();
  if (init) await context.addInitScript(init);
  const page = await context.newPage();
  page.errors = [];
  page.on('pageerror', (e) => page.errors.push(String(e)));
  page.log = [];
  page.on('console', (m) => page.log.push(`${m.type()}: ${m.text()}`));
  await page.goto(url);
  return page;
}

const ACTIONABLE = ['consent', 'register', 'fullscreen', 'message', 'calibration', 'done',
                    'excluded', 'refused', 'declined', 'error']
  .map((s) => `body[data-screen=${s}]`)
  .concat(['#headphones[data-phase=answering]', '#trial[data-phase=answering]']).join(', ');

// Drives a page through whatever it shows until the session ends or `until` says to stop.
// handlers: participant (id to register), consent ('agree' | 'decline'), headphone(trial,
// {quiet, antiphase}) -> the position to pick, trial(page, {seq, block, trial}) -> 'stop' or
// nothing, after answering itself. Resolves with the final screen.
async function drive(page, handlers) {
  for (;;) {
    await page.waitForSelector(ACTIONABLE, {timeout: STEP_TIMEOUT_MS}).catch(async (e) => {
      const where = await page.evaluate(() => [document.body.dataset.screen,
                                               document.body.innerHTML.slice(0, 2000)]);
      throw new Error(`${handlers.participant}: stuck on ${where[0]}: ${where[1]}\n` +
                      `page errors: ${page.errors.join('; ')}\nconsole: ${page.log.join('\n')}\n${e}`);
    });
    const [screen, stepBefore] = await page.evaluate(() => [document.body.dataset.screen,
                                                            document.body.dataset.step]);
    if (['done', 'excluded', 'refused', 'declined', 'error'].includes(screen)) return screen;
    // After a click on a page of its own, the next jsPsych trial must begin.
    const nextStep = () => page.waitForFunction((s) => document.body.dataset.step !== s,
                                                stepBefore, {timeout: STEP_TIMEOUT_MS});
    if (screen === 'consent') {
      assert.match(await page.textContent('[data-testid=consent-text]'), /Einverständnis/);
      await page.getByTestId(`consent-${handlers.consent || 'agree'}`).click();
      await nextStep();
    } else if (screen === 'register') {
      await page.getByTestId('participant-id').fill(handlers.participant);
      await page.getByTestId('start').click();
      await nextStep();
    } else if (screen === 'fullscreen') {
      await page.click('#jspsych-fullscreen-btn');
      await nextStep();
    } else if (screen === 'message') {
      const title = await page.evaluate(() =>
        document.getElementById('message-title')?.textContent ??
        (document.querySelector('[data-testid=instructions-text]') ? '(instructions)' : '?'));
      step(`${handlers.participant}: message: ${title}`);
      if (title === '(instructions)') {
        // Rendered from the researcher's Markdown: a heading and the emphasis.
        assert.equal(await page.textContent('[data-testid=instructions-text] h1'), 'Anleitung');
        assert.equal(await page.textContent('[data-testid=instructions-text] strong'), 'Kopfhörer');
        handlers.sawInstructions = true;
      }
      if (handlers.message && (await handlers.message(title)) === 'stop') return 'stopped';
      await page.getByTestId('continue').click();
      await nextStep();
    } else if (screen === 'calibration') {
      await page.getByTestId('calibration-play').click();
      await page.click('[data-testid=continue]:not([disabled])');
      await nextStep();
      handlers.calibrated = (handlers.calibrated || 0) + 1;
    } else if (screen === 'headphones') {
      const trial = await page.getAttribute('#headphones', 'data-trial');
      handlers.toneLabel = await page.textContent('[data-testid=tone-1]');
      // The sound the page played, fetched again with its token (the server sends the current
      // trial's as often as asked).
      const token = await page.evaluate(() => localStorage.getItem('avp_experiment_token'));
      const wav = await fetch(new URL(`/api/headphones/${trial}.wav`, page.url()),
                              {headers: {Authorization: `Bearer ${token}`}});
      assert.equal(wav.status, 200);
      const tones = readScreeningWav(Buffer.from(await wav.arrayBuffer()));
      const pick = await handlers.headphone(Number(trial), tones);
      if (pick === 'reload') {
        step(`${handlers.participant}: reload at screening trial ${trial}`);
        await page.reload();
        continue;
      }
      if (Number(trial) % 2) await page.getByTestId(`tone-${pick}`).click();
      else await page.keyboard.press(String(pick));  // keys 1, 2, 3 work too
      await page.waitForSelector(`#headphones:not([data-trial="${trial}"]), ` +
                                 'body:not([data-screen=headphones])', {timeout: STEP_TIMEOUT_MS});
    } else {
      const t = await page.evaluate(() => Object.assign({}, document.getElementById('trial').dataset));
      if ((await handlers.trial(page, t)) === 'stop') return 'stopped';
    }
  }
}

const consentArgs = ['--consent', consent, '--instructions', instructions];
let server = await startServer(0, mainDb,
                               ['--practice', '2', '--headphone-check', 'exclude', ...consentArgs]);
const url = server.url;
step(`server at ${url}`);

// Admin routes refuse requests without the admin token.
assert.equal((await fetch(new URL('/api/admin/answers.csv', url))).status, 401);
assert.equal((await fetch(new URL('/api/admin/status', url),
                          {headers: {Authorization: 'Bearer wrong'}})).status, 401);
// The page's files come from our server.
const jspsych = await fetch(new URL('/assets/jspsych.js', url));
assert.equal(jspsych.status, 200);
assert.doesNotMatch(await jspsych.text(), /sourceMappingURL/);

{  // A browser that cannot play H.264/AAC in MP4 is refused.
  const page = await openPage(url, () => {
    HTMLMediaElement.prototype.canPlayType = () => '';
  });
  assert.equal(await drive(page, {participant: 'never'}), 'refused');
  assert.match(await page.textContent('[data-testid=end]'), /cannot play the experiment's videos/);
  await page.context().close();
  step('a browser without H.264/AAC refused');
}
{  // A browser whose scripts fail says so rather than showing a blank page.
  const page = await openPage(url, () => {
    Object.defineProperty(window, 'jsPsychModule', {get: () => undefined, set: () => {}});
  });
  assert.equal(await drive(page, {participant: 'never'}), 'refused');
  assert.match(await page.textContent('[data-testid=end]'), /scripts do not run here/);
  await page.context().close();
  step('a browser whose scripts fail refused');
}
{  // Declining the consent registers nobody.
  const page = await openPage(url);
  assert.equal(await drive(page, {participant: 'never', consent: 'decline'}), 'declined');
  assert.match(await page.textContent('[data-testid=end]'), /nothing was recorded/);
  await page.context().close();
  step('consent declined');
}

// browser-1: the whole session.
const clicked = [];  // {block, trial, response} in session order
const main = {participant: 'browser-1', reloaded: false, killed: false, timeouts: 0,
              screeningReloaded: false, audioBytes: 0, keys: 0, trials: 0};
const page = await openPage(url);
main.headphone = (trial, tones) => {
  if (trial === 3 && !main.screeningReloaded) {
    main.screeningReloaded = true;
    return 'reload';
  }
  return trial === 4 ? tones.antiphase : tones.quiet;  // 5 of 6 right: passes
};
main.message = async (title) => {
  if (main.reloaded && !main.welcomedBack) {  // the reload mid-block resumes there
    assert.equal(title, 'Welcome back');
    main.welcomedBack = true;
  }
  if (main.screeningReloaded && title === 'Sound check') {
    assert.equal(main.calibrated, 2, 'calibrated again after the reload');
  }
};
main.trial = async (p, {seq, block, trial}) => {
  // The stimulus really plays: time advances in a decoded 160x120 picture.
  await p.waitForFunction(() => document.getElementById('video').currentTime > 0.2);
  const video = await p.evaluate(() => ({width: document.getElementById('video').videoWidth,
                                         controls: document.getElementById('video').controls,
                                         audio: document.getElementById('video').webkitAudioDecodedByteCount}));
  assert.equal(video.width, 160);
  assert.equal(video.controls, false);
  main.audioBytes += video.audio;
  const labels = await p.$$eval('#choices button .label', (bs) => bs.map((b) => b.textContent));
  assert.equal(labels.length, 2, 'one button per consonant of the vowel');
  assert.match(labels[0], /^\/([ai])B\1\/$/);
  assert.match(labels[1], /^\/([ai])D\1\/$/);
  assert.deepEqual(await p.$$eval('#choices button kbd', (ks) => ks.map((k) => k.textContent)),
                   ['1', '2']);
  ++main.trials;

  if (!main.reloaded && block === '1' && trial === '2') {  // a reload mid-trial: resumes there
    main.reloaded = true;
    --main.trials;
    step(`reload at trial ${seq}`);
    await p.reload();
    await p.waitForSelector('body[data-screen=fullscreen]', {timeout: STEP_TIMEOUT_MS});
    return;
  }
  if (main.timeouts === 0 && block === '1' && trial === '3') {  // no answer: the time runs out
    ++main.timeouts;
    clicked.push({block, trial, response: ''});
    await p.waitForSelector(`#trial:not([data-seq="${seq}"]), body[data-screen=message]`,
                            {timeout: TIME_LIMIT_S * 1000 + 5000});
    step(`trial ${seq}: time-out`);
    return;
  }
  const response = main.trials % 2 ? 'b' : 'd';
  const byKey = main.trials % 3 === 0;  // every third trial by key: 1 = b, 2 = d
  const answer = async () => {
    if (byKey) {
      await p.keyboard.press(response === 'b' ? '1' : '2');
      ++main.keys;
    } else {
      await p.getByTestId(`choice-${response}`).click();
    }
  };
  if (!main.killed && block === '2' && trial === '2') {  // the server dies before the answer
    main.killed = true;
    const signal = await killServer(server);
    step(`server killed (${signal}) at trial ${seq}`);
    await answer();
    await p.waitForSelector('#connection:has-text("retrying")');
    server = await startServer(server.port, mainDb, server.args);
    step('server restarted on the same port and database');
  } else {
    await answer();
  }
  clicked.push({block, trial, response});
  step(`trial ${seq} (block ${block}, trial ${trial}): ${byKey ? 'key' : 'clicked'} ${response}`);
  await p.waitForSelector(`#trial:not([data-seq="${seq}"]), body:not([data-screen=trial])`,
                          {timeout: STEP_TIMEOUT_MS});
};
assert.equal(await drive(page, main), 'done');
assert.equal(await page.textContent('#end h1'), 'Thank you!');
assert.deepEqual(page.errors, []);
assert.ok(main.audioBytes > 0, 'audio was decoded');
assert.ok(main.killed && main.reloaded && main.welcomedBack && main.screeningReloaded &&
          main.sawInstructions);
assert.ok(main.keys >= 2, 'answered by key');
await page.context().close();
step('browser-1: session done');

// browser-2 picks the antiphase tone (a loudspeaker listener) on the main server, and
// browser-3 fails too on a server that only flags: side by side, as the screening is slow.
const flagServer = await startServer(0, flagDb, ['--practice', '1', '--headphone-check', 'flag',
                                                 '--keys', 'BD', '--page-words', words]);
const flagged = {participant: 'browser-3', headphone: (trial, tones) =>
  (trial <= 3 ? tones.quiet : tones.antiphase)};  // 3 of 6: fails
flagged.message = async (title) => { flagged.titles = (flagged.titles || []).concat(title); };
flagged.trial = async (p, {block, trial}) => {
  assert.deepEqual(await p.$$eval('#choices button kbd', (ks) => ks.map((k) => k.textContent)),
                   ['B', 'D']);
  // --page-words: the German words where given, the English ones elsewhere.
  assert.deepEqual(flagged.titles, ['Sound check', 'Übung']);
  assert.equal(await p.evaluate(() => document.documentElement.lang), 'de');
  assert.equal(await p.textContent('[data-testid=progress]'), 'Practice, trial 1 of 1');
  await p.keyboard.press('d');  // --keys BD: d (either case) is the second button
  flagged.answered = {block, trial, response: 'd'};
  return 'stop';
};
const excluded = {participant: 'browser-2', headphone: (trial, tones) => tones.antiphase};
const [page2, page3] = await Promise.all([openPage(url), openPage(flagServer.url)]);
const [end2, end3] = await Promise.all([drive(page2, excluded), drive(page3, flagged)]);
assert.equal(end2, 'excluded');
assert.match(await page2.textContent('[data-testid=end]'), /needs headphones/);
await page2.reload();  // excluded stays excluded
assert.equal(await drive(page2, excluded), 'excluded');
assert.deepEqual(page2.errors, []);
assert.equal(end3, 'stopped');
assert.equal(flagged.toneLabel, 'Ton 11');  // "Ton 1" and its key
assert.equal(excluded.toneLabel, 'Tone 11');
// The practice's one answer is stored: block 1's introduction follows.
await page3.waitForSelector('body[data-screen=message]', {timeout: STEP_TIMEOUT_MS});
assert.deepEqual(page3.errors, []);
step('browser-2 excluded, browser-3 flagged and answering');
await browser.close();

const progress = (await (await admin(server, '/api/admin/status')).json()).participants;
assert.deepEqual(progress.map((p) => [p.participant, p.headphones, p.headphones_correct]),
                 [['browser-1', 'passed', 5], ['browser-2', 'failed', 0]]);
assert.equal(progress[0].answered, progress[0].trials);
assert.equal(progress[0].replayed, 1, 'the reload sent one video again');
assert.equal(progress[1].answered, 0);
assert.equal(progress[0].browser.browser, 'chrome', 'the browser check is stored');
assert.equal(progress[0].browser.mobile, false);
const flagProgress = (await (await admin(flagServer, '/api/admin/status')).json()).participants;
assert.deepEqual(flagProgress.map((p) => [p.participant, p.headphones, p.headphones_correct]),
                 [['browser-3', 'failed', 3]]);
await killServer(server);
await killServer(flagServer);

function exportRows(db) {
  const csv = path.join(dir, path.basename(db, '.sqlite') + '.csv');
  execFileSync(bin, ['experiment', 'export', '--db', db, '-o', csv], {stdio: 'inherit'});
  const lines = fs.readFileSync(csv, 'utf8').trim().split('\n');
  assert.equal(lines[0], 'participant,group,block,trial,vowel,consonant,item,modality,snr_db,' +
                         'response,correct,rt_ms,headphones');
  return lines.slice(1).map((l) => l.split(','));
}

const rows = exportRows(mainDb);
assert.equal(rows.length, clicked.length);
assert.equal(rows.length, 2 + 2 * 4);  // practice 2, then 2 vowels x 2 modalities x 2 consonants
const group = rows[0][1];
assert.ok(group === 'human' || group === 'avatar');
for (let i = 0; i < rows.length; ++i) {
  const [participant, g, block, trial, vowel, consonant, item, modality, snr, response, correct,
         rt, headphones] = rows[i];
  assert.equal(participant, 'browser-1', 'the excluded participant has no rows');
  assert.equal(g, group);
  assert.equal(block, clicked[i].block, `row ${i + 1} block`);
  assert.equal(trial, clicked[i].trial, `row ${i + 1} trial`);
  assert.equal(response, clicked[i].response, `row ${i + 1} response`);
  assert.equal(correct, response === consonant ? '1' : '0');
  assert.equal(item, `${vowel}${consonant}${vowel}_1`);
  assert.ok((group === 'human' ? ['HAO', 'HAV'] : ['AAO', 'AAV']).includes(modality));
  assert.equal(snr, '');
  assert.equal(headphones, 'passed');
  if (response === '') assert.equal(rt, '');
  else assert.ok(Number(rt) > 0 && Number(rt) <= TIME_LIMIT_S * 1000, `rt ${rt}`);
}
assert.equal(rows.filter((r) => r[9] === '').length, main.timeouts);

const flagRows = exportRows(flagDb);
assert.equal(flagRows.length, 1);
assert.deepEqual([flagRows[0][0], flagRows[0][2], flagRows[0][3], flagRows[0][9], flagRows[0][12]],
                 ['browser-3', 'practice', '1', 'd', 'failed']);
step(`${rows.length} rows exported and checked (${main.timeouts} time-out, ${main.keys} by key), ` +
     'the session survived reloads and a SIGKILL; the failed screening excluded or flagged');
