// reflex-monitor --record game.mcap, read back by independent code: @mcap/core (Foxglove's MCAP
// reader) for the file, @foxglove/omgidl-parser + omgidl-serialization for the CDR messages,
// using only the IDL the file carries as its schema. Every message is checked (team, agent, item,
// payload bytes, times, burst order); then reflex-monitor --replay feeds the same file to the
// monitor's view, which must count exactly the samples the file holds.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync, rmSync } from "node:fs";
import * as L from "./lib.mjs";

const why = L.missing(["@mcap/core", "@foxglove/omgidl-parser", "@foxglove/omgidl-serialization"]);

test("a recording holds every team sample, readable by @mcap/core, and replays", { skip: why ?? false, timeout: 90_000 }, async () => {
  const { McapStreamReader } = await import("@mcap/core");
  const { parseIDL } = await import("@foxglove/omgidl-parser");
  const { MessageReader } = await import("@foxglove/omgidl-serialization");
  const team = "rec" + L.tag, domain = L.unique(100, 30);
  const agents = ["robot1", "robot2"];
  const file = `${L.ensureDir(L.artifacts)}/team_record_${L.tag}.mcap`;
  L.removeRegions(team, agents);
  const procs = [];
  try {
    // The filled items are written by the looping writers: a region whose creator exited and
    // that nobody maps is a crashed run's, replaced by a clean one on the next open (the RTDB).
    procs.push(L.probeLoop(team, "robot1", ["--fill", "66", "--pose", "2,1,0", "--ball-fr", "1.5,0.5,0.8"]),
               L.probeLoop(team, "robot2", ["--fill", "77", "--pose", "-3,-2,0", "--ball-fr", "1,0,0.6"]));
    for (const a of agents) procs.push(L.bridge(team, domain, a));
    const wallStart = BigInt(Date.now() - 1000) * 1_000_000n;
    const out = await L.run(`${L.bin}/reflex-monitor`, ["--team", team, "--domain", String(domain), "--profile", L.profile, "--rtdb-conf", L.conf,
      "--record", file, "--quiet", "--duration-s", "4"]);
    const wallEnd = BigInt(Date.now() + 1000) * 1_000_000n;
    void out;

    // The file, record by record, through Foxglove's reader.
    const reader = new McapStreamReader({ validateCrcs: true });
    reader.append(readFileSync(file));
    const schemas = new Map(), channels = new Map(), messages = [];
    let header = null, footer = false;
    for (let r; (r = reader.nextRecord()) !== undefined;) {
      if (r.type === "Header") header = r;
      else if (r.type === "Schema") schemas.set(r.id, r);
      else if (r.type === "Channel") channels.set(r.id, r);
      else if (r.type === "Message") messages.push(r);
      else if (r.type === "Footer") footer = true;
    }
    assert.ok(reader.done(), "the reader consumed the whole file (magic at both ends)");
    assert.ok(header && footer, "Header and Footer present");
    assert.equal(header.library, "reflex-monitor");
    const byTopic = new Map([...channels.values()].map((c) => [c.topic, c]));
    for (const [topic, type] of [["reflex_rtdb_item", "reflex_team::RtdbItem"], ["reflex_team_beacon", "reflex_team::Beacon"]]) {
      const ch = byTopic.get(topic);
      assert.ok(ch, `channel ${topic}`);
      assert.equal(ch.messageEncoding, "cdr");
      assert.equal(ch.metadata.get("team"), team);
      assert.equal(ch.metadata.get("partition"), `reflex.team.${team}`);
      const s = schemas.get(ch.schemaId);
      assert.equal(s.name, type);
      assert.equal(s.encoding, "omgidl");
      ch.decode = new MessageReader(type, parseIDL(new TextDecoder().decode(s.data)));
    }
    // Every message, decoded from the IDL alone.
    const sizes = { BALL_OM: 48, BALL_FR: 48, OBSTACLES_FR: 168, OBSTACLES_OM: 168, VISION_HEALTH: 1152, POSE: 32, WORLD_BALL: 32,
                    WORLD_OBSTACLES: 272, SIM_TRUTH: 96 };
    const ids = { OBSTACLES_FR: 1, OBSTACLES_OM: 2, BALL_OM: 3, BALL_FR: 4, VISION_HEALTH: 11, POSE: 12, WORLD_BALL: 13, WORLD_OBSTACLES: 14, SIM_TRUTH: 15 };
    const nameOf = Object.fromEntries(Object.entries(ids).map(([k, v]) => [v, k]));
    const filled = { 1: 66, 2: 77 };
    let lastLog = 0n, items = 0, beacons = 0;
    const lastBurst = new Map(), perKey = new Map();
    for (const m of messages) {
      const ch = channels.get(m.channelId);
      assert.ok(m.logTime >= lastLog, "log times in order");
      lastLog = m.logTime;
      assert.ok(m.logTime > wallStart && m.logTime < wallEnd, "log time is the reception wall clock");
      const dt = Number(m.logTime - m.publishTime) / 1e6;
      assert.ok(dt > -5 && dt < 1000, `publish time is the source timestamp, just before reception (${dt} ms)`);
      const v = ch.decode.readMessage(m.data);
      assert.equal(v.team, team);
      assert.ok(v.agent === 1 || v.agent === 2, `agent ${v.agent}`);
      if (ch.topic === "reflex_rtdb_item") {
        ++items;
        const name = nameOf[v.item];
        assert.ok(name, `item ${v.item} is one of the robots' shared items`);
        assert.equal(v.payload.length, sizes[name], name);
        assert.ok(v.age_us_rem <= 999);
        if (!["POSE", "BALL_FR", "BALL_OM", "WORLD_BALL", "WORLD_OBSTACLES"].includes(name))
          assert.ok(v.payload.every((b) => b === filled[v.agent]), `${name} of agent ${v.agent} holds what was written`);
        if (name === "POSE") assert.equal(new DataView(v.payload.buffer, v.payload.byteOffset).getFloat32(8, true), v.agent === 1 ? 2 : -3);
        const key = `${v.agent}/${name}`;
        perKey.set(key, (perKey.get(key) ?? 0) + 1);
      } else {
        ++beacons;
        assert.equal(v.agent_name, `robot${v.agent}`);
        assert.equal(v.cycle_us, 50000);
        assert.equal(v.links.length, 16);
        const prev = lastBurst.get(v.agent);
        if (prev !== undefined) assert.ok(v.burst > prev, "bursts of one agent in order");
        lastBurst.set(v.agent, v.burst);
      }
    }
    console.log(`${messages.length} messages: ${items} items, ${beacons} beacons, ${perKey.size} (agent, item) keys`);
    assert.ok(beacons > 2 * 2 * 15, `beacons of both robots for ~3 s at 20 Hz (${beacons})`);
    assert.equal(perKey.size, 18, "every shared item of both robots recorded");

    // Replay: the monitor's view fed from the file counts exactly what the file holds.
    const snap = JSON.parse(await L.run(`${L.bin}/reflex-monitor`, ["--team", team, "--rtdb-conf", L.conf, "--replay", file, "--once", "--json"]));
    assert.equal(snap.mode, "offline");
    assert.ok(snap.replay.ended);
    for (const a of snap.agents.filter((a) => a.name === "robot1" || a.name === "robot2")) {
      assert.ok(a.seen, `${a.name} seen in the replay`);
      assert.equal(a.bursts_seen, [...messages].filter((m) => channels.get(m.channelId).topic === "reflex_team_beacon" &&
        byTopic.get("reflex_team_beacon").decode.readMessage(m.data).agent === a.number).length, `${a.name}: every beacon replayed`);
      for (const it of a.items) assert.equal(it.receptions, perKey.get(`${a.number}/${it.name}`), `${a.name} ${it.name}: every sample replayed`);
      assert.deepEqual([a.world.WORLD_BALL.value.x, a.world.WORLD_BALL.value.y].map((x) => x.toFixed(2)), a.number === 1 ? ["3.50", "1.50"] : ["-2.00", "-2.00"]);
    }
    // The terminal replay runs to the end at 8x and exits cleanly; seeking past the end is fine.
    await L.run(`${L.bin}/reflex-monitor`, ["--team", team, "--rtdb-conf", L.conf, "--replay", file, "--speed", "8", "--no-color"]);
    await L.run(`${L.bin}/reflex-monitor`, ["--team", team, "--rtdb-conf", L.conf, "--replay", file, "--start-s", "100", "--once", "--json"]);
  } finally {
    for (const p of procs) await L.stop(p);
    L.removeRegions(team, agents);
    rmSync(file, { force: true });
  }
});
