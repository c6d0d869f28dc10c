// Loads a viewer page in headless Chromium, moves the slider, takes screenshots and checks that
// the skeleton is drawn in its bone colour and that the state colour follows the states.
// usage: node viewer_check.cjs NODE_DIR PAGE.html SCREENSHOT_DIR
"use strict";
const path = require("path");
const fs = require("fs");
const os = require("os");
const zlib = require("zlib");
const [nodeDir, page, shotDir] = process.argv.slice(2);
const { chromium } = require(path.join(path.resolve(nodeDir), "node_modules", "playwright-core"));

let passed = 0, failed = 0;
function check(name, ok, detail) {
  if (ok) { passed++; } else { failed++; console.log("FAIL: " + name + (detail ? " (" + detail + ")" : "")); }
}

// 8-bit RGB/RGBA PNG decoder (what Chromium's screenshots are).
function decodePng(buffer) {
  let at = 8, width = 0, height = 0, type = 0;
  const idat = [];
  while (at < buffer.length) {
    const length = buffer.readUInt32BE(at), name = buffer.toString("ascii", at + 4, at + 8);
    if (name === "IHDR") { width = buffer.readUInt32BE(at + 8); height = buffer.readUInt32BE(at + 12); type = buffer[at + 17]; }
    if (name === "IDAT") idat.push(buffer.subarray(at + 8, at + 8 + length));
    at += 12 + length;
  }
  const bpp = type === 6 ? 4 : 3, stride = width * bpp;
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const out = Buffer.alloc(stride * height);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    for (let i = 0; i < stride; ++i) {
      const v = raw[y * (stride + 1) + 1 + i];
      const a = i >= bpp ? out[y * stride + i - bpp] : 0, u = y ? out[(y - 1) * stride + i] : 0;
      const c = y && i >= bpp ? out[(y - 1) * stride + i - bpp] : 0;
      let p = v;
      if (filter === 1) p += a;
      else if (filter === 2) p += u;
      else if (filter === 3) p += (a + u) >> 1;
      else if (filter === 4) {
        const q = a + u - c, pa = Math.abs(q - a), pb = Math.abs(q - u), pc = Math.abs(q - c);
        p += pa <= pb && pa <= pc ? a : pb <= pc ? u : c;
      }
      out[y * stride + i] = p & 255;
    }
  }
  return { width, height, pixel: (x, y) => [0, 1, 2].map(k => out[(y * width + x) * bpp + k]) };
}
function hexRgb(hex) { return [1, 3, 5].map(i => parseInt(hex.substr(i, 2), 16)); }
function near(a, b, tolerance) { return a.every((v, k) => Math.abs(v - b[k]) <= tolerance); }
function countColour(image, rgb, tolerance) {
  let n = 0;
  for (let y = 0; y < image.height; ++y) for (let x = 0; x < image.width; ++x) n += near(image.pixel(x, y), rgb, tolerance);
  return n;
}

(async () => {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "switchdyn-chromium-"));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: "/usr/bin/chromium",
    headless: true,
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync"],
    viewport: { width: 1400, height: 900 },
  });
  try {
    const tab = context.pages()[0] || await context.newPage();
    const foreign = [];
    await tab.route("**/*", route => {
      const url = route.request().url();
      if (url.startsWith("file:") || url.startsWith("data:")) return route.continue();
      foreign.push(url);
      return route.abort();
    });
    const errors = [];
    tab.on("pageerror", e => errors.push(String(e)));
    await tab.goto("file://" + path.resolve(page));
    await tab.waitForFunction(() => window.switchdynViewer !== undefined, null, { timeout: 10000 });
    const info = await tab.evaluate(() => ({
      frames: window.switchdynViewer.numFrames, states: window.switchdynViewer.states(0),
      stateColours: window.switchdynViewer.stateColours, motionColours: window.switchdynViewer.motionColours,
    }));
    check("page has frames", info.frames > 1, "frames " + info.frames);
    check("page has states", info.states.length === info.frames);
    // Two frames in different states: the first frame, and the first frame whose state differs.
    const a = 0, b = info.states.findIndex(s => s !== info.states[0]);
    check("the states change somewhere", b > 0);
    const shots = {};
    for (const frame of [a, b]) {
      // Move the slider as a user would: set its value and fire its input event.
      await tab.$eval("#slider", (el, v) => { el.value = String(v); el.dispatchEvent(new Event("input", { bubbles: true })); }, frame);
      check("slider moved the page to frame " + frame, await tab.evaluate(() => window.switchdynViewer.getFrame()) === frame);
      const view = decodePng(await tab.locator("#view-0").screenshot({ path: path.join(shotDir, "view_" + frame + ".png") }));
      const bone = countColour(view, hexRgb(info.motionColours[0]), 10);
      check("skeleton drawn in its bone colour at frame " + frame, bone > 100, bone + " pixels");
      if (info.motionColours.length > 1) {
        const predicted = decodePng(await tab.locator("#view-1").screenshot());
        const n = countColour(predicted, hexRgb(info.motionColours[1]), 10);
        check("prediction drawn in its colour at frame " + frame, n > 100, n + " pixels");
      }
      const swatch = decodePng(await tab.locator("#state-swatch").screenshot());
      const centre = swatch.pixel(swatch.width >> 1, swatch.height >> 1);
      const want = hexRgb(info.stateColours[info.states[frame]]);
      check("state swatch shows state " + info.states[frame] + " at frame " + frame, near(centre, want, 4),
            "got " + centre + " want " + want);
      shots[frame] = { view, centre };
    }
    check("state colour changes where the state changes", !near(shots[a].centre, shots[b].centre, 4));
    let moved = 0;
    for (let y = 0; y < shots[a].view.height; ++y) for (let x = 0; x < shots[a].view.width; ++x) {
      moved += !near(shots[a].view.pixel(x, y), shots[b].view.pixel(x, y), 0);
    }
    check("the pose differs between the two frames", moved > 50, moved + " pixels differ");
    await tab.screenshot({ path: path.join(shotDir, "page.png") });
    // Play advances the frame on its own.
    await tab.$eval("#slider", el => { el.value = "0"; el.dispatchEvent(new Event("input", { bubbles: true })); });
    await tab.click("#play");
    await tab.waitForTimeout(400);
    await tab.click("#play");
    check("play advances the frames", await tab.evaluate(() => window.switchdynViewer.getFrame()) > 0);
    check("no script errors", errors.length === 0, errors.join("; "));
    check("no network requests", foreign.length === 0, foreign.join(", "));
  } finally {
    await context.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
  console.log(passed + " passed, " + failed + " failed");
  process.exit(failed ? 1 : 0);
})().catch(e => { console.log("FAIL: " + e.stack); process.exit(1); });
