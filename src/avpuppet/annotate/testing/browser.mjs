// Test-only: a page in Debian's chromium, driven by playwright-core (never a downloaded
// browser), for the annotate pages' browser tests. withPage(url, run) opens a fresh profile,
// runs `run(page)`, and fails on page errors, console errors or any request that leaves the
// server (the pages must be self-contained).
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

import {chromium} from 'playwright-core';

const CHROMIUM = process.env.AVP_CHROMIUM || '/usr/bin/chromium';
// No GPU, no network beyond 127.0.0.1, no first-run or background services: the browser must
// behave the same on every machine and never reach out.
const CHROMIUM_ARGS = [
  '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync',
];

// `allowed` filters problems the test provokes on purpose (e.g. a 400 it asks for).
export async function withPage(url, run, allowed = () => false) {
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'avp-chromium-'));
  let context = null;
  try {
    context = await chromium.launchPersistentContext(userDataDir, {
      executablePath: CHROMIUM,
      headless: true,
      args: CHROMIUM_ARGS,
      viewport: {width: 1280, height: 900},
    });
    const page = context.pages()[0] || await context.newPage();
    page.setDefaultTimeout(20000);
    const problems = [];
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
    page.on('request', (r) => {
      const u = new URL(r.url());
      if (u.origin !== new URL(url).origin && u.protocol !== 'data:') problems.push(`request: ${r.url()}`);
    });
    await run(page);
    assert.deepEqual(problems.filter((p) => !allowed(p)), [],
                     'no page errors, console errors or outside requests');
  } finally {
    if (context) await context.close();
    fs.rmSync(userDataDir, {recursive: true, force: true});
  }
}
