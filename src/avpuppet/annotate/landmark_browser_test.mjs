// The landmark correction page in a real headless browser (testing/browser.mjs). Run by
// annotate_browser_test.sh, which starts the server on a fixture review folder
// (testing/fixture_review.h) and passes its URL and folder:
//
//   node landmark_browser_test.mjs http://127.0.0.1:PORT/ REVIEW_DIR
//
// It reviews as a person would - drags a landmark with the mouse and saves, rejects a frame with
// the keyboard, confirms one untouched, zooms, resets - and checks landmark_corrections.json from
// here and that a reload shows the saved landmarks.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';

import {withPage} from './testing/browser.mjs';

const [url, reviewDir] = process.argv.slice(2);
if (!url || !reviewDir) {
  console.error('usage: node landmark_browser_test.mjs URL REVIEW_DIR');
  process.exit(2);
}

function step(text) { console.log(`landmark_browser_test: ${text}`); }

const review = JSON.parse(fs.readFileSync(path.join(reviewDir, 'landmark_review.json'), 'utf8'));
const tracked = (id) => review.items.find((item) => item.id === id).tracked;

function readDecisions() {
  const file = path.join(reviewDir, 'landmark_corrections.json');
  return fs.existsSync(file) ? JSON.parse(fs.readFileSync(file, 'utf8')).items : {};
}

async function expectFrame(page, id) {
  await page.waitForFunction(
      (want) => document.getElementById('item-title').textContent === want &&
                document.getElementById('canvas').dataset.loaded === want, id);
}

async function expectStatus(page, state, progress) {
  await page.waitForFunction(
      (want) => document.getElementById('status').dataset.state === want, state);
  if (progress) assert.equal(await page.getByTestId('progress').textContent(), progress);
}

const points = (page) => page.evaluate(() => window.avpLandmarks.points());

// Drags landmark k by (dx, dy) crop pixels with the mouse, in small steps as a hand would.
async function drag(page, k, dx, dy) {
  const start = await page.evaluate((i) => window.avpLandmarks.clientPoint(i), k);
  const scale = await page.evaluate(() => window.avpLandmarks.scale());
  await page.mouse.move(start.x, start.y);
  await page.mouse.down();
  await page.mouse.move(start.x + dx * scale, start.y + dy * scale, {steps: 8});
  await page.mouse.up();
}

async function run(page) {
  step(`loading ${url}`);
  await page.goto(url);
  await expectFrame(page, 'frame-001');
  assert.equal(await page.getByTestId('progress').textContent(), '0 of 3 reviewed');
  assert.match(await page.getByTestId('decision').textContent(), /not reviewed yet \(low confidence\)/);
  assert.deepEqual(await points(page), tracked('frame-001'), 'the tracked landmarks are shown');

  step('frame-001: drag the lower lip\'s middle (57) 6 px down, then S');
  await drag(page, 57, 0, 6);
  await expectStatus(page, 'dirty');
  const moved = await points(page);
  assert.ok(Math.abs(moved[57][1] - (tracked('frame-001')[57][1] + 6)) < 0.5,
            `landmark 57 followed the mouse: ${moved[57]} vs ${tracked('frame-001')[57]}`);
  assert.ok(Math.abs(moved[57][0] - tracked('frame-001')[57][0]) < 0.5);
  assert.deepEqual(moved[56], tracked('frame-001')[56], 'the others stay');
  await page.keyboard.press('s');
  await expectStatus(page, 'saved', '1 of 3 reviewed');
  let saved = readDecisions();
  assert.equal(saved['frame-001'].decision, 'corrected');
  assert.ok(Math.abs(saved['frame-001'].points[57][1] - moved[57][1]) < 0.01);
  assert.deepEqual(saved['frame-001'].points[8], tracked('frame-001')[8]);

  step('frame-002: zoom in at the mouth, then R rejects the frame');
  await page.keyboard.press('ArrowRight');
  await expectFrame(page, 'frame-002');
  const before = await page.evaluate(() => window.avpLandmarks.scale());
  const mouth = await page.evaluate(() => window.avpLandmarks.clientPoint(62));
  await page.mouse.move(mouth.x, mouth.y);
  await page.mouse.wheel(0, -400);
  await page.waitForFunction((s) => window.avpLandmarks.scale() > 1.5 * s, before);
  const after = await page.evaluate(() => window.avpLandmarks.clientPoint(62));
  assert.ok(Math.hypot(after.x - mouth.x, after.y - mouth.y) < 2, 'the zoom keeps the point under the pointer');
  await page.keyboard.press('r');
  await expectStatus(page, 'saved', '2 of 3 reviewed');
  assert.deepEqual(readDecisions()['frame-002'], {decision: 'rejected'});

  step('frame-003: Next, then Save untouched confirms the tracked landmarks');
  await page.getByTestId('next').click();
  await expectFrame(page, 'frame-003');
  await page.getByTestId('save').click();
  await expectStatus(page, 'saved', '3 of 3 reviewed');
  saved = readDecisions();
  assert.equal(saved['frame-003'].decision, 'accepted');
  assert.deepEqual(saved['frame-003'].points, tracked('frame-003'));

  step('reload at #frame-001: the correction is shown; Reset and Save make it accepted');
  await page.goto(`${url}#frame-001`);
  await page.reload();
  await expectFrame(page, 'frame-001');
  assert.ok(Math.abs((await points(page))[57][1] - moved[57][1]) < 0.01);
  assert.match(await page.getByTestId('decision').textContent(), /corrected by a person/);
  await page.getByTestId('reset').click();
  await expectStatus(page, 'dirty');
  assert.deepEqual(await points(page), tracked('frame-001'));
  await page.getByTestId('save').click();
  await expectStatus(page, 'saved', '3 of 3 reviewed');
  assert.equal(readDecisions()['frame-001'].decision, 'accepted');

  step('a point dropped far off the face is refused and changes nothing');
  const file = fs.readFileSync(path.join(reviewDir, 'landmark_corrections.json'), 'utf8');
  await drag(page, 8, 0, 400);
  await page.keyboard.press('s');
  await expectStatus(page, 'error');
  assert.match(await page.getByTestId('status').textContent(), /frame-001.*point 8 lies far outside the face/);
  assert.equal(fs.readFileSync(path.join(reviewDir, 'landmark_corrections.json'), 'utf8'), file);
}

await withPage(url, run, (problem) => /status of 400/.test(problem));
step('passed');
