// Browser tests of viewer pages written by `foliate view` (and by the
// fixture program): the page loads offline with no console errors, the
// canvas is not blank, the timeline slider moves the robot, the mode label
// changes at a transition, play/pause runs the clock. Screenshots are kept in
// $FOLIATE_VIEWER_ARTIFACTS.
//
// tracked.html (a still robot, a sphere moving along the plan's
// obstacle_tracks): the sphere is drawn, follows its track and is what
// changes in the picture.
//
// Environment: FOLIATE_VIEWER_ARTIFACTS (folder with regrasp.html,
// dual_cell.html and tracked.html; screenshots are written there), FOLIATE_CHROMIUM (default
// /usr/bin/chromium).
import assert from 'node:assert/strict';
import { existsSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { after, before, describe, test } from 'node:test';

import { differingFraction, launchBrowser, nonBackgroundFraction, openPage, snapshot } from './browser.mjs';

const artifacts = process.env.FOLIATE_VIEWER_ARTIFACTS;
if (!artifacts) throw new Error('set FOLIATE_VIEWER_ARTIFACTS to the folder with the pages');

async function screenshot(page, name) {
  writeFileSync(join(artifacts, `${name}.png`), await page.screenshot());
}

// Moves the slider as a user does: a mouse click at the fraction of its width.
async function clickSlider(page, fraction) {
  const box = await page.locator('#timeline').boundingBox();
  // The thumb's centre travels between half a thumb width from each end.
  const thumb = 16;
  await page.mouse.click(box.x + thumb / 2 + fraction * (box.width - thumb), box.y + box.height / 2);
}

// Sets the slider to time t through its input event (exact times).
async function slideTo(page, t) {
  await page.evaluate((time) => {
    const slider = document.getElementById('timeline');
    slider.value = String(time);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
  }, t);
}

let browser;
before(async () => {
  browser = await launchBrowser();
});
after(async () => {
  if (browser) await browser.close();
});

// regrasp: fixture pick-and-place plan through `foliate view`; dual_cell: two
// arms with a hand-over (fixture page); reach: a `foliate plan` motion plan
// (no transitions) through `foliate view`.
const pages = [
  { name: 'regrasp', transitions: true },
  { name: 'dual_cell', transitions: true },
  { name: 'reach', transitions: false },
];

for (const { name, transitions: hasTransitions } of pages) {
  describe(`${name}.html`, () => {
    const file = join(artifacts, `${name}.html`);
    let page;
    let problems;

    before(async () => {
      assert.ok(existsSync(file), `${file} missing: the viewer fixture tests write it`);
      ({ page, problems } = await openPage(browser.context, file));
    });
    after(async () => {
      if (page) await page.close();
    });

    test('loads from disk with no errors and no network', async () => {
      const error = await page.evaluate(() => window.foliateViewer.error);
      assert.equal(error, null);
      assert.deepEqual(problems.page, []);
      assert.deepEqual(problems.console, []);
      assert.deepEqual(problems.network, []);
      for (const id of ['play', 'timeline', 'mode-label']) assert.equal(await page.locator(`#${id}`).count(), 1, `#${id}`);
      assert.equal(await page.locator('#view canvas').count(), 1);
    });

    test('the canvas is not blank', async () => {
      await slideTo(page, await page.evaluate(() => window.foliateViewer.t0));
      await screenshot(page, `${name}-start`);
      await snapshot(page, 'start');
      const drawn = await nonBackgroundFraction(page, 'start');
      assert.ok(drawn > 0.02, `only ${(100 * drawn).toFixed(2)}% of the canvas differs from the background`);
    });

    test('moving the slider changes the robot pose', async () => {
      await clickSlider(page, 0.0);
      await snapshot(page, 'slider-0');
      const jointsBefore = await page.evaluate(() => window.foliateViewer.jointValues());
      await clickSlider(page, 0.45);
      await screenshot(page, `${name}-slider-45`);
      await snapshot(page, 'slider-45');
      const jointsLater = await page.evaluate(() => window.foliateViewer.jointValues());
      const t = await page.evaluate(() => window.foliateViewer.time());
      const { t0, t1 } = await page.evaluate(() => ({ t0: window.foliateViewer.t0, t1: window.foliateViewer.t1 }));
      assert.ok(t > t0 + 0.3 * (t1 - t0) && t < t0 + 0.6 * (t1 - t0), `slider click set t = ${t}`);
      const moved = Object.keys(jointsBefore).filter((k) => Math.abs(jointsBefore[k] - jointsLater[k]) > 1e-3);
      assert.ok(moved.length > 0, 'no joint moved');
      const changed = await differingFraction(page, 'slider-0', 'slider-45');
      assert.ok(changed > 0.002, `only ${(100 * changed).toFixed(3)}% of the pixels changed`);
    });

    test('the mode label changes at a transition', { skip: !hasTransitions && 'plan without transitions' }, async () => {
      const { transitions, segments } = await page.evaluate(() => ({
        transitions: window.foliateViewer.transitions,
        segments: window.foliateViewer.segments,
      }));
      assert.ok(transitions.length >= 2, 'the fixture plans grasp and release');
      assert.equal(await page.locator('.transition-mark').count(), transitions.length);
      for (const [k, transition] of transitions.entries()) {
        await slideTo(page, transition.t - 0.05);
        const beforeText = await page.locator('#mode-label').textContent();
        await slideTo(page, transition.t + 0.05);
        const afterText = await page.locator('#mode-label').textContent();
        assert.equal(beforeText, segments[transition.from].text);
        assert.equal(afterText, segments[transition.to].text);
        assert.notEqual(beforeText, afterText);
        await screenshot(page, `${name}-transition-${k}`);
      }
      assert.match(segments[transitions[0].to].text, /^transfer · cube in /);
    });

    test('the mode label names the segment and mode', async () => {
      const { segments, t0 } = await page.evaluate(() => ({ segments: window.foliateViewer.segments, t0: window.foliateViewer.t0 }));
      await slideTo(page, t0);
      assert.equal(await page.locator('#mode-label').textContent(), segments[0].text);
      assert.match(segments[0].text, / · cube (on|in) /);
    });

    test('play runs the clock and pause stops it', async () => {
      const { t0, t1 } = await page.evaluate(() => ({ t0: window.foliateViewer.t0, t1: window.foliateViewer.t1 }));
      await slideTo(page, t0);
      // Slow enough that the pause click lands before a short plan ends.
      await page.selectOption('#speed', '0.25');
      await page.click('#play');
      assert.equal(await page.locator('#play').textContent(), 'Pause');
      const advanced = t0 + Math.min(0.05, (t1 - t0) / 10);
      await page.waitForFunction((t) => window.foliateViewer.time() > t, advanced, { timeout: 10000 });
      await page.click('#play');
      assert.equal(await page.evaluate(() => window.foliateViewer.playing()), false);
      assert.equal(await page.locator('#play').textContent(), 'Play');
      const stopped = await page.evaluate(() => window.foliateViewer.time());
      await page.waitForTimeout(200);
      assert.equal(await page.evaluate(() => window.foliateViewer.time()), stopped);
      assert.deepEqual(problems.console, []);
      assert.deepEqual(problems.page, []);
    });
  });
}

// The fixture's tracked plan (viewer_fixture.cpp, make_tracked_plan): the
// robot stands still for 3 s while "sphere" moves from y = -0.8 (t = 0.5 s)
// over y = 0 (t = 1.5 s) to y = 0.8 (t = 2.5 s) at x = 0.6, z = 0.7.
describe('tracked.html', () => {
  const file = join(artifacts, 'tracked.html');
  let page;
  let problems;

  before(async () => {
    assert.ok(existsSync(file), `${file} missing: the viewer fixture tests write it`);
    ({ page, problems } = await openPage(browser.context, file));
  });
  after(async () => {
    if (page) await page.close();
  });

  test('loads with no errors', async () => {
    assert.equal(await page.evaluate(() => window.foliateViewer.error), null);
    assert.deepEqual(problems.page, []);
    assert.deepEqual(problems.console, []);
    assert.deepEqual(problems.network, []);
  });

  test('the sphere follows its track', async () => {
    const expected = [
      [0.0, -0.8],
      [0.5, -0.8],
      [1.0, -0.4],
      [1.5, 0.0],
      [2.25, 0.6],
      [3.0, 0.8],
    ];
    for (const [t, y] of expected) {
      await slideTo(page, t);
      const p = await page.evaluate(() => window.foliateViewer.obstaclePosition('sphere'));
      assert.ok(p, 'the page has no obstacle "sphere"');
      assert.ok(Math.abs(p[0] - 0.6) < 1e-6 && Math.abs(p[1] - y) < 1e-6 && Math.abs(p[2] - 0.7) < 1e-6,
        `at t = ${t} the sphere is at ${p}, expected (0.6, ${y}, 0.7)`);
    }
  });

  test('the sphere is drawn and moves in the picture', async () => {
    await slideTo(page, 0.5);
    await snapshot(page, 'sphere-left');
    await screenshot(page, 'tracked-0.5');
    const joints = await page.evaluate(() => window.foliateViewer.jointValues());
    await slideTo(page, 1.5);
    await snapshot(page, 'sphere-middle');
    await screenshot(page, 'tracked-1.5');
    assert.deepEqual(await page.evaluate(() => window.foliateViewer.jointValues()), joints, 'the robot moved');
    // The robot stands still: the pixels that change are the sphere's, where
    // it left and where it arrived.
    const changed = await differingFraction(page, 'sphere-left', 'sphere-middle');
    assert.ok(changed > 0.005, `only ${(100 * changed).toFixed(3)}% of the pixels changed`);
    await slideTo(page, 1.5);
    await snapshot(page, 'sphere-middle-again');
    assert.equal(await differingFraction(page, 'sphere-middle', 'sphere-middle-again'), 0);
  });
});
