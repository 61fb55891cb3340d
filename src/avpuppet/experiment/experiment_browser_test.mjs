// A whole session of the experiment in a real headless browser: Debian's chromium, driven by
// playwright-core (never a downloaded browser). Run by experiment_browser_test.sh, which makes
// a small manifest of real H.264/AAC videos:
//
//   node experiment_browser_test.mjs AVPUPPET MANIFEST DB ANSWERS_CSV
//
// It starts `avpuppet experiment serve`, registers as a participant, answers by clicking, lets
// one trial time out, reloads the page mid-block, kills the server with SIGKILL mid-session
// and starts it again on the same port and database, finishes the session, then exports the
// answers and checks every row against what was clicked.
import assert from 'node:assert/strict';
import {spawn, execFileSync} from 'node:child_process';
import fs from 'node:fs';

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
const [bin, manifest, db, answersCsv] = process.argv.slice(2);
if (!answersCsv) {
  console.error('usage: node experiment_browser_test.mjs AVPUPPET MANIFEST DB ANSWERS_CSV');
  process.exit(2);
}

function step(text) { console.log(`experiment_browser_test: ${text}`); }

// Starts the server; resolves with {child, url} once it prints its URL.
function startServer(port) {
  const child = spawn(bin, ['experiment', 'serve', '--manifest', manifest, '--db', db,
                            '--port', String(port), '--admin-token', ADMIN, '--practice', '2',
                            '--repetitions', '1', '--time-limit', String(TIME_LIMIT_S)],
                      {stdio: ['ignore', 'pipe', 'pipe']});
  let out = '', err = '';
  child.stderr.on('data', (d) => { err += d; });
  return new Promise((resolve, reject) => {
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/serving \d+ stimuli at (http:\/\/127\.0\.0\.1:(\d+)\/)/);
      if (m && out.includes('admin token ' + ADMIN)) resolve({child, url: m[1], port: Number(m[2])});
    });
    child.on('exit', (code) => reject(new Error(`server exited (${code}): ${out} ${err}`)));
  });
}

function killServer(server) {
  return new Promise((resolve) => {
    server.child.removeAllListeners('exit');
    server.child.on('exit', (code, signal) => resolve(signal));
    server.child.kill('SIGKILL');
  });
}

let server = await startServer(0);
// However this script ends (a failed assertion too), the server does not outlive it.
process.on('exit', () => { if (server.child.exitCode === null) server.child.kill('SIGKILL'); });
const url = server.url;
step(`server at ${url}`);

// Admin routes refuse requests without the admin token.
assert.equal((await fetch(new URL('/api/admin/answers.csv', url))).status, 401);
assert.equal((await fetch(new URL('/api/admin/status', url),
                          {headers: {Authorization: 'Bearer wrong'}})).status, 401);

const browser = await chromium.launch({executablePath: CHROMIUM, args: CHROMIUM_ARGS});
const page = await browser.newPage();
const pageErrors = [];
page.on('pageerror', (e) => pageErrors.push(String(e)));
await page.goto(url);
await page.waitForSelector('body[data-screen=register]');
await page.getByTestId('participant-id').fill('browser-1');
await page.getByTestId('start').click();

const clicked = [];  // {block, trial, response} in session order
let trials = 0, timeouts = 0, reloaded = false, killed = false, audioBytes = 0;
for (;;) {
  await page.waitForSelector('body[data-screen=message], body[data-screen=done], ' +
                             '#trial[data-phase=answering]');
  const screen = await page.evaluate(() => document.body.dataset.screen);
  if (screen === 'done') break;
  if (screen === 'message') {
    step(`message: ${await page.textContent('#message-title')}`);
    await page.getByTestId('continue').click();
    continue;
  }
  const {seq, block, trial} = await page.evaluate(() => Object.assign({}, document.getElementById('trial').dataset));
  // The stimulus really plays: time advances in a decoded 160x120 picture.
  await page.waitForFunction(() => document.getElementById('video').currentTime > 0.2);
  const video = await page.evaluate(() => ({width: document.getElementById('video').videoWidth,
                                            controls: document.getElementById('video').controls,
                                            audio: document.getElementById('video').webkitAudioDecodedByteCount}));
  assert.equal(video.width, 160);
  assert.equal(video.controls, false);
  audioBytes += video.audio;
  const buttons = await page.$$eval('#choices button', (bs) => bs.map((b) => b.textContent));
  assert.equal(buttons.length, 2, 'one button per consonant of the vowel');
  assert.match(buttons[0], /^\/([ai])B\1\/$/);
  assert.match(buttons[1], /^\/([ai])D\1\/$/);
  ++trials;

  if (!reloaded && block === '1' && trial === '2') {  // a reload mid-trial: resumes there
    reloaded = true;
    --trials;
    step(`reload at trial ${seq}`);
    await page.reload();
    await page.waitForSelector('body[data-screen=message]');
    assert.equal(await page.textContent('#message-title'), 'Welcome back');
    continue;
  }
  if (timeouts === 0 && block === '1' && trial === '3') {  // no click: the time runs out
    ++timeouts;
    clicked.push({block, trial, response: ''});
    await page.waitForSelector(`#trial:not([data-seq="${seq}"]), body[data-screen=message]`,
                               {timeout: TIME_LIMIT_S * 1000 + 5000});
    step(`trial ${seq}: time-out`);
    continue;
  }
  const response = trials % 2 ? 'b' : 'd';
  if (!killed && block === '2' && trial === '2') {  // the server dies before the answer
    killed = true;
    const signal = await killServer(server);
    step(`server killed (${signal}) at trial ${seq}`);
    await page.getByTestId(`choice-${response}`).click();
    await page.waitForSelector('#connection:has-text("retrying")');
    server = await startServer(server.port);
    step('server restarted on the same port and database');
  } else {
    await page.getByTestId(`choice-${response}`).click();
  }
  clicked.push({block, trial, response});
  step(`trial ${seq} (block ${block}, trial ${trial}): clicked ${response}`);
}
assert.equal(await page.textContent('#done h1'), 'Thank you!');
assert.deepEqual(pageErrors, []);
assert.ok(audioBytes > 0, 'audio was decoded');
assert.ok(killed && reloaded);
await browser.close();

const status = await fetch(new URL('/api/admin/status', url), {headers: {Authorization: `Bearer ${ADMIN}`}});
assert.equal(status.status, 200);
const progress = (await status.json()).participants;
assert.equal(progress.length, 1);
assert.equal(progress[0].answered, progress[0].trials);
assert.equal(progress[0].replayed, 1, 'the reload sent one video again');
await killServer(server);

execFileSync(bin, ['experiment', 'export', '--db', db, '-o', answersCsv], {stdio: 'inherit'});
const lines = fs.readFileSync(answersCsv, 'utf8').trim().split('\n');
assert.equal(lines[0], 'participant,group,block,trial,vowel,consonant,item,modality,snr_db,' +
                       'response,correct,rt_ms');
const rows = lines.slice(1).map((l) => l.split(','));
assert.equal(rows.length, clicked.length);
assert.equal(rows.length, 2 + 2 * 4);  // practice 2, then 2 vowels x 2 modalities x 2 consonants
const group = rows[0][1];
assert.ok(group === 'human' || group === 'avatar');
for (let i = 0; i < rows.length; ++i) {
  const [participant, g, block, trial, vowel, consonant, item, modality, snr, response, correct,
         rt] = rows[i];
  assert.equal(participant, 'browser-1');
  assert.equal(g, group);
  assert.equal(block, clicked[i].block, `row ${i + 1} block`);
  assert.equal(trial, clicked[i].trial, `row ${i + 1} trial`);
  assert.equal(response, clicked[i].response, `row ${i + 1} response`);
  assert.equal(correct, response === consonant ? '1' : '0');
  assert.equal(item, `${vowel}${consonant}${vowel}_1`);
  assert.ok((group === 'human' ? ['HAO', 'HAV'] : ['AAO', 'AAV']).includes(modality));
  assert.equal(snr, '');
  if (response === '') assert.equal(rt, '');
  else assert.ok(Number(rt) > 0 && Number(rt) <= TIME_LIMIT_S * 1000, `rt ${rt}`);
}
assert.equal(rows.filter((r) => r[9] === '').length, timeouts);
step(`${rows.length} rows exported and checked (${timeouts} time-out), session survived a ` +
     'reload and a SIGKILL');
