// Shared by the team's node tests: paths from the environment CTest sets, unique names per run
// (other suites run on this machine at the same time), child processes that are always reaped,
// and polling with a deadline.
import { spawn } from "node:child_process";
import { existsSync, mkdirSync, rmSync } from "node:fs";
import { setTimeout as sleep } from "node:timers/promises";

export const bin = process.env.REFLEX_BIN;          // build/bin
export const src = process.env.REFLEX_SOURCE;       // the checkout
export const artifacts = process.env.REFLEX_ARTIFACTS;  // where screenshots and recordings stay
export const conf = `${src}/config/rtdb.conf`;
export const profile = `${src}/config/dds/loopback.xml`;

/** Why the test cannot run here, or null. */
export function missing(modules) {
  if (!bin || !src || !artifacts) return "REFLEX_BIN / REFLEX_SOURCE / REFLEX_ARTIFACTS not set (run through ctest)";
  for (const m of modules) if (!existsSync(new URL(`./node_modules/${m}`, import.meta.url))) return `npm package ${m} missing: ./run.sh test installs them`;
  return null;
}

export function unique(base, span) { return base + (process.pid % span); }
export const tag = String(process.pid);

const children = new Set();
process.on("exit", () => { for (const c of children) try { c.kill("SIGKILL"); } catch {} });

/** Start a program; its output is kept (out, err) and it is killed when the test process exits. */
export function start(file, args, opts = {}) {
  const c = spawn(file, args, { stdio: ["ignore", "pipe", "pipe"], ...opts });
  c.out = ""; c.err = "";
  c.stdout.on("data", (d) => { c.out += d; });
  c.stderr.on("data", (d) => { c.err += d; });
  c.done = new Promise((resolve) => c.on("exit", (code, signal) => { children.delete(c); resolve({ code, signal }); }));
  children.add(c);
  return c;
}

/** Run to completion; rejects on a non-zero exit with its stderr. */
export async function run(file, args) {
  const c = start(file, args);
  const r = await c.done;
  if (r.code !== 0) throw new Error(`${file} ${args.join(" ")}: exit ${r.code} ${r.signal ?? ""}\n${c.err}`);
  return c.out;
}

export async function stop(c, signal = "SIGTERM") {
  if (c.exitCode === null && c.signalCode === null) c.kill(signal);
  return c.done;
}

/** Poll `cond` every 50 ms until it returns a truthy value or `ms` pass. */
export async function waitFor(cond, ms, what, show) {
  const end = Date.now() + ms;
  let last;
  while (Date.now() < end) {
    try { last = await cond(); if (last) return last; } catch (e) { last = e; }
    await sleep(50);  // polling interval, not synchronisation
  }
  const seen = show ? await show().catch((e) => e.message) : undefined;
  throw new Error(`timed out after ${ms} ms waiting for ${what}${last instanceof Error ? ": " + last.message : ""}` +
                  (seen !== undefined ? ` (seen: ${JSON.stringify(seen)})` : ""));
}

export function region(team, agent) { return `reflex.test.${team}.${agent}`; }
export function removeRegions(team, agents) {
  for (const a of agents) rmSync(`/dev/shm/${region(team, a)}`, { force: true });
}
export function bridge(team, domain, agent) {
  return start(`${bin}/reflex-bridge`, ["--agent", agent, "--team", team, "--domain", String(domain), "--profile", profile,
    "--rtdb-conf", conf, "--rtdb-name", region(team, agent), "--quiet"]);
}
export async function probe(team, agent, args) {
  return run(`${bin}/team-world-probe`, ["--conf", conf, "--agent", agent, "--region", region(team, agent), ...args]);
}
/** The same, rewriting every 50 ms until stopped (a tracker's fresh results). */
export function probeLoop(team, agent, args) {
  return start(`${bin}/team-world-probe`, ["--conf", conf, "--agent", agent, "--region", region(team, agent), "--every-ms", "50", "--for-s", "100", ...args]);
}
export function ensureDir(d) { mkdirSync(d, { recursive: true }); return d; }
