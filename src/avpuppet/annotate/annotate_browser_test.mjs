// The annotation page in a real headless browser (testing/browser.mjs: Debian's chromium,
// driven by playwright-core). Run by annotate_browser_test.sh, which starts the server on a
// fixture selection (testing/fixture_selection.h) and passes its URL and folder:
//
//   node annotate_browser_test.mjs http://127.0.0.1:PORT/ SELECTION_DIR
//
// It labels as a person would - keyboard on the sliders, the Save button, save-on-next - then
// checks annotations.json from here and that a reload shows the saved values; marks an item
// "can't tell / not visible".
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';

import {withPage} from './testing/browser.mjs';

const [url, selectionDir] = process.argv.slice(2);
if (!url || !selectionDir) {
  console.error('usage: node annotate_browser_test.mjs URL SELECTION_DIR');
  process.exit(2);
}

function step(text) { console.log(`annotate_browser_test: ${text}`); }

function readLabels() {
  return JSON.parse(fs.readFileSync(path.join(selectionDir, 'annotations.json'), 'utf8')).labels;
}

async function bytesOf(src) {
  const response = await fetch(new URL(src, url));
  assert.equal(response.status, 200, `GET ${src}`);
  return Buffer.from(await response.arrayBuffer());
}

// Waits until both images show what their current src asks for.
async function imagesLoaded(page) {
  await page.waitForFunction(() => {
    const crop = document.getElementById('crop');
    const avatar = document.getElementById('avatar');
    return crop.complete && crop.naturalWidth > 0 && avatar.complete && avatar.naturalWidth > 0 &&
           avatar.dataset.loadedSrc === avatar.src;
  });
}

async function avatarSrc(page) { return page.getAttribute('[data-testid=avatar]', 'src'); }

// Moves a slider with the keyboard, one step per key press, as a person fine-tuning it would.
async function nudge(page, key, steps) {
  const slider = page.getByTestId(`slider-${key}`);
  await slider.focus();
  for (let i = 0; i < Math.abs(steps); ++i) await slider.press(steps > 0 ? 'ArrowUp' : 'ArrowDown');
}

async function sliderValue(page, key) {
  return Number(await page.getByTestId(`slider-${key}`).inputValue());
}

async function expectTitle(page, id) {
  await page.waitForFunction(
      (want) => document.getElementById('item-title').textContent === want, id);
}

async function expectSaved(page, progress) {
  await page.waitForFunction(() => document.getElementById('status').dataset.state === 'saved');
  assert.equal(await page.getByTestId('status').textContent(), 'saved');
  assert.equal(await page.getByTestId('progress').textContent(), progress);
}

async function run(page) {
  step(`loading ${url}`);
  await page.goto(url);
  await expectTitle(page, 'eye_l-000');
  await imagesLoaded(page);
  assert.equal(await page.getByTestId('progress').textContent(), '0 of 4 labelled');
  assert.match(await page.getByTestId('label-source').textContent(), /landmarks/);
  assert.equal(await sliderValue(page, 'eyelid'), 0.15, 'the eyelid starts at the landmarks\' 0.15');
  assert.equal(await page.locator('#sliders input[type=range]').count(), 1);

  step('eye item: eyelid 0.15 -> 0.73 with the keyboard, then Save');
  const openSrc = await avatarSrc(page);
  await nudge(page, 'eyelid', 58);
  assert.equal(await sliderValue(page, 'eyelid'), 0.73);
  assert.equal(await page.getByTestId('value-eyelid').textContent(), '0.73');
  assert.equal(await page.getByTestId('status').getAttribute('data-state'), 'dirty');
  // The avatar is re-requested once the slider rests (a slow key press may show a value on the
  // way): wait for the final one.
  await page.waitForFunction(() => /eyelid=0\.73/.test(document.getElementById('avatar').src));
  await imagesLoaded(page);
  const closedSrc = await avatarSrc(page);
  assert.equal(closedSrc, '/api/avatar.png?region=eye_l&eyelid=0.73');
  assert.notDeepEqual(await bytesOf(closedSrc), await bytesOf(openSrc),
                      'the avatar image changes with the eyelid');
  await page.getByTestId('save').click();
  await expectSaved(page, '1 of 4 labelled');
  assert.deepEqual(readLabels()['eye_l-000'], {eyelid: 0.73, source: 'person'});

  step('right arrow twice (from the focused slider) to the first mouth item');
  await page.keyboard.press('ArrowRight');
  await expectTitle(page, 'eye_r-001');
  await page.keyboard.press('ArrowRight');
  await expectTitle(page, 'mouth-002');
  await imagesLoaded(page);
  assert.equal(await page.locator('#sliders input[type=range]').count(), 4);
  assert.equal(await page.getByTestId('slider-eyelid').count(), 0);
  for (const key of ['tongue_tb', 'tongue_td', 'tongue_ttv', 'tongue_tth'])
    assert.equal(await sliderValue(page, key), 0, `${key} starts at rest`);

  step('mouth item: TB 1.5, TTV -0.75, then Next (saves first)');
  const restSrc = await avatarSrc(page);
  await nudge(page, 'tongue_tb', 30);
  await nudge(page, 'tongue_ttv', -15);
  assert.equal(await sliderValue(page, 'tongue_tb'), 1.5);
  assert.equal(await sliderValue(page, 'tongue_ttv'), -0.75);
  await page.waitForFunction(() => /ttv=-0\.75/.test(document.getElementById('avatar').src));
  await imagesLoaded(page);
  const tongueSrc = await avatarSrc(page);
  assert.match(tongueSrc, /region=mouth&tb=1\.50&td=0\.00&ttv=-0\.75&tth=0\.00/);
  assert.notDeepEqual(await bytesOf(tongueSrc), await bytesOf(restSrc),
                      'the avatar image changes with the tongue');
  await page.getByTestId('next').click();
  await expectTitle(page, 'mouth-003');
  assert.equal(await page.getByTestId('progress').textContent(), '2 of 4 labelled');

  step('annotations.json holds exactly what was set');
  const labels = readLabels();
  assert.deepEqual(labels, {
    'eye_l-000': {eyelid: 0.73, source: 'person'},
    'eye_r-001': {eyelid: 0.6, source: 'landmarks'},
    'mouth-002': {tongue_tb: 1.5, tongue_td: 0, tongue_ttv: -0.75, tongue_tth: 0, source: 'person'},
  });

  step('reload: the saved values are shown');
  await page.goto(url);
  await expectTitle(page, 'eye_l-000');
  await imagesLoaded(page);
  assert.equal(await sliderValue(page, 'eyelid'), 0.73);
  assert.match(await avatarSrc(page), /eyelid=0\.73/);
  assert.match(await page.getByTestId('label-source').textContent(), /person/);
  assert.equal(await page.getByTestId('progress').textContent(), '2 of 4 labelled');
  await page.getByTestId('item-mouth-002').click();
  await expectTitle(page, 'mouth-002');
  await imagesLoaded(page);
  assert.equal(await sliderValue(page, 'tongue_tb'), 1.5);
  assert.equal(await sliderValue(page, 'tongue_td'), 0);
  assert.equal(await sliderValue(page, 'tongue_ttv'), -0.75);
  assert.equal(await sliderValue(page, 'tongue_tth'), 0);
  assert.equal(await page.getByTestId('status').textContent(), 'saved');

  step('a rejected save shows its error and changes nothing');
  const before = fs.readFileSync(path.join(selectionDir, 'annotations.json'), 'utf8');
  const reply = await page.evaluate(async () => {
    const r = await fetch('/api/labels', {method: 'POST', headers: {'Content-Type': 'application/json'},
                                          body: '{"mouth-002": {"tongue_tb": 7}}'});
    return {status: r.status, body: await r.json()};
  });
  assert.equal(reply.status, 400);
  assert.match(reply.body.error, /mouth-002/);
  assert.equal(fs.readFileSync(path.join(selectionDir, 'annotations.json'), 'utf8'), before);

  step("mouth item: can't tell (N), then Save: stored as not visible, the sliders set aside");
  await page.getByTestId('item-mouth-003').click();
  await expectTitle(page, 'mouth-003');
  await imagesLoaded(page);
  assert.equal(await page.getByTestId('badin').isVisible(), true, 'the units diagram shows');
  const crop = await page.evaluate(() => {
    const img = document.getElementById('crop');
    return {shown: img.getBoundingClientRect().width, natural: img.naturalWidth};
  });
  assert.ok(crop.shown >= 2 * crop.natural, `the crop is enlarged (${crop.shown} px for ${crop.natural})`);
  await page.locator('body').press('n');
  assert.equal(await page.getByTestId('not-visible').isChecked(), true);
  assert.equal(await page.getByTestId('slider-tongue_tb').isDisabled(), true);
  await page.getByTestId('save').click();
  await expectSaved(page, '3 of 4 labelled');
  assert.deepEqual(readLabels()['mouth-003'], {not_visible: true, source: 'person'});
  assert.match(await page.getByTestId('label-source').textContent(), /not visible/);

  step('reload: still marked not visible; an eye item has no units diagram');
  await page.goto(`${url}#mouth-003`);
  await expectTitle(page, 'mouth-003');
  assert.equal(await page.getByTestId('not-visible').isChecked(), true);
  await page.getByTestId('item-eye_l-000').click();
  await expectTitle(page, 'eye_l-000');
  assert.equal(await page.getByTestId('not-visible').isChecked(), false);
  assert.equal(await page.getByTestId('badin').isVisible(), false);
}

// The rejected save above logs a 400 on the console; only other problems count.
await withPage(url, run, (problem) => /status of 400/.test(problem));
step('passed');
