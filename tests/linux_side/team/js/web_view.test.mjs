// reflex-monitor --web in a real browser: headless Chromium from Debian driven by puppeteer-core.
// Two bridges share their world state; the page must show each robot on the field (drawn to
// scale: the robot's colour at its pose), its ball estimate in field coordinates, vision health,
// TDMA slots and link health; then follow the data as it changes (the ball moves, a robot is
// killed -> LOST). Another address than loopback needs the token. The screenshot is kept.
import { test } from "node:test";
import assert from "node:assert/strict";
import { mkdtempSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import * as L from "./lib.mjs";

const why = L.missing(["puppeteer-core"]);

test("the web view shows the team and follows its data", { skip: why ?? false, timeout: 110_000 }, async () => {
  const { default: puppeteer } = await import("puppeteer-core");
  const team = "web" + L.tag, domain = L.unique(60, 40), port = L.unique(20000, 20000) + 5000;
  const agents = ["robot1", "robot2"];
  L.removeRegions(team, agents);
  const profileDir = mkdtempSync(`${tmpdir()}/rfx-chromium-`);
  let browser, mon, mon2;
  const procs = [];
  try {
    // The robots' trackers: fresh results every 50 ms (a sighting older than 1 s is no ball).
    let tracker1 = L.probeLoop(team, "robot1", ["--pose", "2,1,0", "--ball-fr", "1.5,0.5,0.8", "--obstacle-om", "0.5,1.0",
      "--truth", "2,1,0,3.6,1.4", "--health", "4"]);
    procs.push(tracker1, L.probeLoop(team, "robot2", ["--pose", "-3,-2,1.5707963", "--ball-fr", "1,0,0.6", "--health", "2"]));
    const bridges = agents.map((a) => L.bridge(team, domain, a));
    procs.push(...bridges);
    mon = L.start(`${L.bin}/reflex-monitor`, ["--team", team, "--domain", String(domain), "--profile", L.profile, "--rtdb-conf", L.conf,
      "--web", `127.0.0.1:${port}`, "--quiet", "--interval-ms", "200"]);
    await L.waitFor(() => /web view at/.test(mon.err), 10_000, "the monitor's web server");
    browser = await puppeteer.launch({
      executablePath: "/usr/bin/chromium", headless: true, userDataDir: profileDir,
      args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"],
    });
    const page = await browser.newPage();
    await page.setViewport({ width: 1500, height: 1100 });
    await page.goto(`http://127.0.0.1:${port}/`);
    const text = (sel) => page.$eval(sel, (e) => e.textContent).catch(() => null);
    const alive = (a) => page.$eval(`#agent-${a}`, (e) => e.dataset.alive === "true").catch(() => false);

    // Both robots alive, their balls in field coordinates (pose + robot-frame sighting).
    await L.waitFor(async () => (await alive("robot1")) && (await alive("robot2")), 20_000, "both robots alive on the page");
    await L.waitFor(async () => (await text("#ball-robot1")) === "3.50, 1.50", 10_000, "robot1's ball at (3.5, 1.5)", () => text("#agent-robot1"));
    await L.waitFor(async () => (await text("#ball-robot2")) === "-3.00, -1.00", 10_000, "robot2's ball at (-3, -1)", () => text("#agent-robot2"));
    assert.equal(await text("#team"), team);
    assert.match(await text("#agent-robot1"), /Avoid_Fr/, "vision health tasks shown");
    assert.match(await text("#agent-robot1"), /sim_truth/, "the pose's source shown");
    assert.match(await text("#agent-robot1"), /robot2/, "link health lists the team-mate");
    // Drawn to scale: the 20 x 14 m area (field + 1 m margin) on the 1000 x 700 canvas is 50 px/m;
    // robot1 (colour #4fc3f7) at (2, 1) -> pixel (600, 300); robot2 (#81c784) at (-3, -2) -> (350, 450).
    const pixel = (x, y) => page.$eval("#field", (c, x, y) => [...c.getContext("2d").getImageData(x, y, 1, 1).data], x, y);
    const near = (p, rgb) => p.slice(0, 3).every((v, i) => Math.abs(v - rgb[i]) < 40);
    await L.waitFor(async () => near(await pixel(600, 292), [0x4f, 0xc3, 0xf7]), 5_000, "robot1's colour at its pose on the field");
    await L.waitFor(async () => near(await pixel(342, 450), [0x81, 0xc7, 0x84]), 5_000, "robot2's colour at its pose on the field");
    assert.ok(near(await pixel(500 + 50 * 3.5, 350 - 50 * 1.5), [0xff, 0x98, 0x00]), "robot1's ball estimate drawn in orange at (3.5, 1.5)");
    const tdma = await page.$eval("#tdma", (c) => [...c.getContext("2d").getImageData(0, 0, c.width, c.height).data].some((v, i) => i % 4 === 3 && v > 0));
    assert.ok(tdma, "the TDMA timeline is drawn");

    // The data changes: the ball moves behind robot1 -> the page follows.
    await L.stop(tracker1);
    tracker1 = L.probeLoop(team, "robot1", ["--pose", "2,1,0", "--ball-fr", "-1,0,0.7"]);
    procs.push(tracker1);
    await L.waitFor(async () => (await text("#ball-robot1")) === "1.00, 1.00", 10_000, "robot1's ball moving to (1, 1)", () => text("#agent-robot1"));
    // robot2's bridge is killed -> LOST on the page within a few leases.
    await L.stop(bridges[1], "SIGKILL");
    await L.waitFor(async () => (await text("#agent-robot2 [data-role=state]")) === "LOST", 10_000, "robot2 shown LOST");
    assert.equal(await alive("robot1"), true);
    const frames = await page.$eval("body", (b) => Number(b.dataset.frames));
    assert.ok(frames > 5, `the page kept receiving snapshots (${frames})`);
    const shot = `${L.ensureDir(L.artifacts)}/team_web_view.png`;
    await page.screenshot({ path: shot, fullPage: true });
    console.log(`screenshot: ${shot}`);

    // Not loopback: the token is required (only 127.0.0.1 is ever contacted).
    const port2 = port + 1;
    mon2 = L.start(`${L.bin}/reflex-monitor`, ["--team", team, "--domain", String(domain), "--profile", L.profile, "--rtdb-conf", L.conf,
      "--web", `0.0.0.0:${port2}`, "--quiet"]);
    const url = await L.waitFor(() => (mon2.err.match(/web view at (\S+)/) || [])[1], 10_000, "the second monitor's URL");
    const token = new URL(url).searchParams.get("token");
    assert.ok(token && token.length >= 16, `a token is generated for ${url}`);
    assert.equal((await fetch(`http://127.0.0.1:${port2}/api/snapshot`)).status, 401);
    assert.equal((await fetch(`http://127.0.0.1:${port2}/api/snapshot?token=wrong`)).status, 401);
    assert.equal((await fetch(`http://127.0.0.1:${port2}/api/snapshot?token=${token}`)).status, 200);
  } finally {
    if (browser) await browser.close();
    for (const p of [mon, mon2, ...procs]) if (p) await L.stop(p);
    L.removeRegions(team, agents);
    rmSync(profileDir, { recursive: true, force: true });
  }
});
