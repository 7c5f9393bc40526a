// Serves a recording to rerun's web viewer, loads it in headless Chromium, waits until
// the views are drawn and saves PNGs of the whole window. Run by `screenshot` (the
// shell script beside it, which checks that the tools are installed); see README.md.
//
//   node screenshot.mjs RUN.rrd OUT_DIR [--seek FRACTION]... [--timeout SECS]
//
// The recording is served over HTTP from this process (with a CORS header, so that
// the viewer's page, on another port, may fetch it), the viewer's page by
// `rerun --serve-web`, both on free ports of 127.0.0.1. `viewer.png` is the window
// once drawn, at the time the viewer shows after loading; each `--seek F` adds
// `viewer-at-F.png` with the time cursor moved to that fraction of the timeline.
//
// Exit status: 0 with the PNGs written; 1 when the views never got drawn in time
// (the last picture is saved as `failed.png`, to look at); 2 for bad arguments.

import fs from "node:fs";
import http from "node:http";
import net from "node:net";
import path from "node:path";
import { spawn } from "node:child_process";
import puppeteer from "puppeteer-core";
import { PNG } from "pngjs";

const WIDTH = 1600;
const HEIGHT = 1000;

function usage(message) {
  console.error(`screenshot.mjs: ${message}\nusage: node screenshot.mjs RUN.rrd OUT_DIR [--seek FRACTION]... [--timeout SECS]`);
  process.exit(2);
}

const args = process.argv.slice(2);
const positional = [];
const seeks = [];
let timeoutSecs = 300;
for (let i = 0; i < args.length; i++) {
  if (args[i] === "--seek") {
    const f = Number(args[++i]);
    if (!(f >= 0 && f <= 1)) usage(`--seek takes a fraction of the timeline in 0..1, not \`${args[i]}\``);
    seeks.push(f);
  } else if (args[i] === "--timeout") {
    timeoutSecs = Number(args[++i]);
    if (!(timeoutSecs > 0)) usage(`--timeout takes seconds, not \`${args[i]}\``);
  } else {
    positional.push(args[i]);
  }
}
if (positional.length !== 2) usage("expected RUN.rrd and OUT_DIR");
const [rrdPath, outDir] = positional;
if (!fs.existsSync(rrdPath)) usage(`no such file \`${rrdPath}\``);
fs.mkdirSync(outDir, { recursive: true });

/// A port nobody listens on now.
function freePort() {
  return new Promise((resolve, reject) => {
    const server = net.createServer();
    server.on("error", reject);
    server.listen(0, "127.0.0.1", () => {
      const { port } = server.address();
      server.close(() => resolve(port));
    });
  });
}

/// Serves the one file at `/run.rrd`.
function serveRecording(port) {
  const server = http.createServer((req, res) => {
    if (req.url.split("?")[0] !== "/run.rrd") {
      res.writeHead(404).end();
      return;
    }
    res.writeHead(200, {
      "Content-Type": "application/octet-stream",
      "Access-Control-Allow-Origin": "*",
      "Content-Length": fs.statSync(rrdPath).size,
    });
    fs.createReadStream(rrdPath).pipe(res);
  });
  return new Promise((resolve) => server.listen(port, "127.0.0.1", () => resolve(server)));
}

/// Waits until something answers HTTP on the port.
async function waitForHttp(port, secs) {
  const deadline = Date.now() + secs * 1000;
  while (Date.now() < deadline) {
    const ok = await new Promise((resolve) => {
      http.get({ host: "127.0.0.1", port, path: "/" }, (res) => { res.resume(); resolve(true); })
        .on("error", () => resolve(false));
    });
    if (ok) return;
    await new Promise((r) => setTimeout(r, 250));
  }
  throw new Error(`nothing answers on 127.0.0.1:${port} after ${secs} s`);
}

/// Statistics of a region given as fractions of the window: the standard deviation of
/// the luminance and the number of distinct colours (quantized to 4 bits a channel).
export function regionStats(png, [x0, y0, x1, y1]) {
  const colours = new Set();
  let n = 0, sum = 0, sum2 = 0;
  for (let y = Math.floor(y0 * png.height); y < Math.floor(y1 * png.height); y++) {
    for (let x = Math.floor(x0 * png.width); x < Math.floor(x1 * png.width); x++) {
      const i = (png.width * y + x) * 4;
      const [r, g, b] = [png.data[i], png.data[i + 1], png.data[i + 2]];
      colours.add(((r >> 4) << 8) | ((g >> 4) << 4) | (b >> 4));
      const l = 0.2126 * r + 0.7152 * g + 0.0722 * b;
      n++; sum += l; sum2 += l * l;
    }
  }
  const mean = sum / n;
  return { stddev: Math.sqrt(Math.max(0, sum2 / n - mean * mean)), colours: colours.size };
}

/// Where the 3D view is in the blueprint taskgram writes (left column, top), as
/// fractions of the window, inside the viewer's side panels.
const VIEW_3D = [0.2, 0.1, 0.45, 0.5];

/// Drawn: the 3D view's region shows a scene (shades and edges), not the uniform
/// background of the loading screen.
function drawn(png) {
  const s = regionStats(png, VIEW_3D);
  return { ok: s.stddev > 6 && s.colours >= 24, ...s };
}

/// The collapsed time panel's bar (the blueprint taskgram writes collapses it): the
/// x of the timeline's start and end and the y of its middle, in pixels of the window.
const TIME_BAR = { x0: 256, x1: 1392, y: 986 };
/// The play/pause button at the bar's left: blue while playing.
const PLAY_BUTTON = { x: 18, y: 986 };

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function playing(png) {
  const i = (png.width * PLAY_BUTTON.y + PLAY_BUTTON.x) * 4;
  const [r, g, b] = [png.data[i], png.data[i + 1], png.data[i + 2]];
  return b > 180 && r < 80;
}

const root = typeof process.getuid === "function" && process.getuid() === 0;
const rerun = process.env.RERUN || "rerun";
const [filePort, webPort, grpcPort] = [await freePort(), await freePort(), await freePort()];
const fileServer = await serveRecording(filePort);
const fileUrl = `http://127.0.0.1:${filePort}/run.rrd`;
// With a URL the web viewer opens by itself, `--serve-web` only hosts the viewer.
const viewer = spawn(
  rerun,
  ["--serve-web", "--bind", "127.0.0.1", "--web-viewer-port", String(webPort), "--port", String(grpcPort), fileUrl],
  { stdio: ["ignore", "ignore", "pipe"] },
);
let viewerLog = "";
viewer.stderr.on("data", (d) => { viewerLog += d; });
const stopViewer = () => { if (viewer.exitCode === null) viewer.kill("SIGTERM"); };
process.on("exit", stopViewer);

let browser = null;
let status = 1;
try {
  await waitForHttp(webPort, 60);
  browser = await puppeteer.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: [
      "--use-angle=swiftshader",
      "--enable-unsafe-swiftshader",
      "--ignore-gpu-blocklist",
      `--window-size=${WIDTH},${HEIGHT}`,
      ...(root ? ["--no-sandbox"] : []),
    ],
    defaultViewport: { width: WIDTH, height: HEIGHT },
    protocolTimeout: 600_000,
  });
  const page = await browser.newPage();
  page.on("pageerror", (e) => console.error(`page error: ${e.message}`));
  const url = `http://127.0.0.1:${webPort}/?url=${encodeURIComponent(fileUrl)}`;
  await page.goto(url, { waitUntil: "domcontentloaded", timeout: 120_000 });

  /// Polls until the 3D view is drawn on two polls in a row, and with `still` until
  /// the window stops changing too (paused after a seek, every view redrawn);
  /// software rendering takes about a minute for the first frame.
  async function settle(what, still) {
    const deadline = Date.now() + timeoutSecs * 1000;
    let last = null;
    let drawnBefore = false;
    let png = null;
    while (Date.now() < deadline) {
      await new Promise((r) => setTimeout(r, 4000));
      png = PNG.sync.read(Buffer.from(await page.screenshot({ type: "png" })));
      const d = drawn(png);
      const same = last !== null && Buffer.compare(last, png.data) === 0;
      last = png.data;
      console.error(`screenshot (${what}): 3D view stddev ${d.stddev.toFixed(1)}, ${d.colours} colours${same ? ", unchanged" : ""}`);
      if (d.ok && (still ? same : drawnBefore)) return { png, ok: true };
      drawnBefore = d.ok;
    }
    return { png, ok: false };
  }

  const first = await settle("loading", false);
  if (!first.ok) {
    if (first.png) fs.writeFileSync(path.join(outDir, "failed.png"), PNG.sync.write(first.png));
    throw new Error(`the viewer did not draw the 3D view within ${timeoutSecs} s (still the loading screen?); see ${path.join(outDir, "failed.png")}`);
  }
  const written = [path.join(outDir, "viewer.png")];
  fs.writeFileSync(written[0], PNG.sync.write(first.png));
  for (const f of seeks) {
    // A slow press and a small drag: the viewer draws a frame in several hundred
    // milliseconds with software rendering, and must see the button held.
    const x = TIME_BAR.x0 + f * (TIME_BAR.x1 - TIME_BAR.x0);
    await page.mouse.move(x - 2, TIME_BAR.y);
    await sleep(1000);
    await page.mouse.down();
    await sleep(1000);
    await page.mouse.move(x, TIME_BAR.y, { steps: 2 });
    await sleep(1000);
    await page.mouse.up();
    await sleep(1000);
    const now = PNG.sync.read(Buffer.from(await page.screenshot({ type: "png" })));
    if (playing(now)) await page.mouse.click(PLAY_BUTTON.x, PLAY_BUTTON.y, { delay: 500 });
    // Out of the way of the views, so no hover tooltip shows.
    await page.mouse.move(WIDTH - 5, 5);
    const shot = await settle(`at ${f}`, true);
    const file = path.join(outDir, `viewer-at-${f}.png`);
    fs.writeFileSync(file, PNG.sync.write(shot.png));
    if (!shot.ok) throw new Error(`after seeking to ${f} the 3D view is not drawn; see ${file}`);
    written.push(file);
  }
  for (const file of written) console.log(file);
  status = 0;
} catch (e) {
  console.error(`screenshot: ${e.message}`);
  if (viewerLog) console.error(`rerun said:\n${viewerLog}`);
} finally {
  if (browser) await browser.close();
  fileServer.close();
  stopViewer();
}
process.exit(status);
