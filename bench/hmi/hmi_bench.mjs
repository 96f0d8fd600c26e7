// bench/hmi: what the operator page and the Foxglove bridge cost the demo cell.
// Three runs of the same cell at RATE Hz for SECONDS each: without either,
// with hmi_web and one page client (reads the event stream, fetches every
// announced frame, as the page does), with foxglove_bridge and one client
// subscribed to the derived cloud, scene and tf and the raw grasps, gripper
// status and health (a 3-D panel and a plot; not the raw 3.7 MB cloud).
// Prints, per run: the cloud->GraspCommand and objects->GraspCommand latency
// (p50, p99; stamps of an independent `vacgrasp topic echo`), frames planned,
// and the process's CPU (utime+stime over the window, % of one core).
// Usage: node hmi_bench.mjs VACGRASP SOURCE_DIR [RATE] [SECONDS]
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import WebSocket from 'ws';
import wsProtocol from '@foxglove/ws-protocol';
const { FoxgloveClient } = wsProtocol;

const [exe, src, rateArg, secondsArg] = process.argv.slice(2);
const RATE = Number(rateArg || 30), SECONDS = Number(secondsArg || 30), WARMUP_S = 8;
const HMI_PORT = 18099, WS_PORT = 18799;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const hz = 100;  // USER_HZ: the unit of utime and stime in /proc/PID/stat on Linux

const blocks = {
  hmi: `  - id: hmi
    plugin: hmi_web
    params: {port: ${HMI_PORT}}
    inputs:
      cloud: {topic: /camera/cloud, queue: {depth: 1, policy: latest}}
      objects: /vacgrasp/objects
      grasps: /vacgrasp/grasps
      gripper: {topic: /gripper/status, queue: {depth: 50, policy: latest}}
      cell: {topic: /cell/status, queue: {depth: 50, policy: latest}}
      health: /vacgrasp/health`,
  foxglove: `  - {id: foxglove, plugin: foxglove_bridge, params: {port: ${WS_PORT}}}`,
};

function graph(variant) {
  let t = fs.readFileSync(new URL('./cell.yaml.in', import.meta.url), 'utf8');
  t = t.replaceAll('@SRC@', src).replaceAll('@RATE@', String(RATE));
  t = t.replaceAll('@HMI@', variant === 'hmi' ? blocks.hmi : '').replaceAll('@FOXGLOVE@', variant === 'foxglove' ? blocks.foxglove : '');
  const f = path.join(fs.mkdtempSync(path.join(os.tmpdir(), 'vg-hmi-bench-')), `${variant}.yaml`);
  fs.writeFileSync(f, t);
  return f;
}

function cpuTicks(pid) {
  const s = fs.readFileSync(`/proc/${pid}/stat`, 'utf8');
  const f = s.slice(s.lastIndexOf(')') + 2).split(' ');
  return Number(f[11]) + Number(f[12]);  // utime + stime
}

function echo(file, topic, seconds, into) {
  const p = spawn(exe, ['topic', 'echo', topic, '--graph', file, '--format', 'json', '--max-elements', '1',
                        '--duration', String(seconds), '--wait', '5'], { stdio: ['ignore', 'pipe', 'ignore'] });
  let buf = '';
  p.stdout.on('data', (d) => {
    buf += d;
    let at;
    while ((at = buf.indexOf('\n')) >= 0) { const l = buf.slice(0, at); buf = buf.slice(at + 1); if (l.startsWith('{')) into.push(JSON.parse(l)); }
  });
  return new Promise((r) => p.on('exit', r));
}

async function pageClient(stop) {
  // The page's traffic: the event stream, and each announced frame fetched once the previous one arrived.
  const res = await fetch(`http://127.0.0.1:${HMI_PORT}/events`);
  const reader = res.body.getReader();
  const dec = new TextDecoder();
  let buf = '', loading = false, frames = 0;
  while (!stop.done) {
    const { value, done } = await reader.read();
    if (done) break;
    buf += dec.decode(value, { stream: true });
    let at;
    while ((at = buf.indexOf('\n\n')) >= 0) {
      const rec = buf.slice(0, at); buf = buf.slice(at + 2);
      if (rec.startsWith('event: frame') && !loading) {
        loading = true;
        fetch(`http://127.0.0.1:${HMI_PORT}/frame.bmp`).then((r) => r.arrayBuffer()).then(() => { frames++; loading = false; }, () => { loading = false; });
      }
    }
  }
  reader.cancel().catch(() => {});
  return frames;
}

function foxgloveClient() {
  const client = new FoxgloveClient({ ws: new WebSocket(`ws://127.0.0.1:${WS_PORT}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
  const stats = { messages: 0, bytes: 0 };
  // What an engineer's layout subscribes to: the 3-D panel's three derived
  // topics and the raw grasps, gripper status and health (not the raw 3.7 MB cloud).
  const wanted = new Set(['/foxglove/camera/cloud', '/foxglove/scene', '/foxglove/tf', '/vacgrasp/grasps', '/gripper/status', '/vacgrasp/health']);
  client.on('advertise', (list) => { for (const c of list) if (wanted.has(c.topic)) client.subscribe(c.id); });
  client.on('message', ({ data }) => { stats.messages++; stats.bytes += data.byteLength; });
  return { client, stats };
}

const ns = (t) => t.sec * 1e9 + t.nanosec;
const pct = (v, q) => { if (!v.length) return NaN; const s = [...v].sort((a, b) => a - b); return s[Math.min(s.length - 1, Math.max(0, Math.ceil(q * s.length) - 1))]; };

async function run(variant) {
  const file = graph(variant);
  const log = fs.openSync(file + '.log', 'w');
  const proc = spawn(exe, ['run', file, '--duration', String(WARMUP_S + SECONDS + 60)], { stdio: ['ignore', log, log] });
  const exited = new Promise((r) => proc.on('exit', (code) => { if (code) console.log(`${variant}: vacgrasp run exited with ${code}: see ${file}.log`); r(); }));
  await sleep(WARMUP_S * 1000);
  const stop = { done: false };
  let page = null, fox = null;
  if (variant === 'hmi') page = pageClient(stop);
  if (variant === 'foxglove') fox = foxgloveClient();
  const grasps = [], objects = [];
  const echoes = Promise.all([echo(file, '/vacgrasp/grasps', SECONDS + 5, grasps), echo(file, '/vacgrasp/objects', SECONDS + 5, objects)]);
  await sleep(5000);  // the readers' discovery
  const c0 = cpuTicks(proc.pid), t0 = Date.now();
  await sleep(SECONDS * 1000);
  const c1 = cpuTicks(proc.pid), t1 = Date.now();
  await echoes;
  stop.done = true;
  const pageFrames = page ? await Promise.race([page, sleep(2000).then(() => -1)]) : 0;
  if (fox) fox.client.close();
  proc.kill('SIGTERM');
  await exited;
  const objStamp = new Map(objects.map((o) => [ns(o.header.source_stamp), ns(o.header.stamp)]));
  const e2e = grasps.map((g) => (ns(g.header.stamp) - ns(g.header.source_stamp)) / 1e6);
  const plan = grasps.filter((g) => objStamp.has(ns(g.header.source_stamp))).map((g) => (ns(g.header.stamp) - objStamp.get(ns(g.header.source_stamp))) / 1e6);
  return { variant, commands: grasps.length, e2e50: pct(e2e, 0.5), e2e99: pct(e2e, 0.99), plan50: pct(plan, 0.5), plan99: pct(plan, 0.99),
           cpu: (100 * (c1 - c0) / hz) / ((t1 - t0) / 1000), client: page ? `page: ${pageFrames} frames fetched` : fox ? `foxglove: ${fox.stats.messages} msgs, ${(fox.stats.bytes / 1e6).toFixed(0)} MB` : '' };
}

console.log(`hmi_bench: demo cell at ${RATE} Hz, ${SECONDS} s per run, load average ${os.loadavg().map((l) => l.toFixed(2)).join(' ')}`);
const rows = [];
for (const v of ['base', 'hmi', 'foxglove']) rows.push(await run(v));
console.log('| run | GraspCommands | cloud->grasps p50 / p99 ms | objects->grasps p50 / p99 ms | process CPU % of a core | client |');
console.log('|---|---|---|---|---|---|');
for (const r of rows) console.log(`| ${r.variant} | ${r.commands} | ${r.e2e50.toFixed(1)} / ${r.e2e99.toFixed(1)} | ${r.plan50.toFixed(1)} / ${r.plan99.toFixed(1)} | ${r.cpu.toFixed(1)} | ${r.client} |`);
const base = rows[0];
for (const r of rows.slice(1)) {
  console.log(`${r.variant}: CPU +${(r.cpu - base.cpu).toFixed(1)} % of a core; objects->grasps p99 ${(r.plan99 - base.plan99) >= 0 ? '+' : ''}${(r.plan99 - base.plan99).toFixed(1)} ms`);
}
console.log(`load average at the end ${os.loadavg().map((l) => l.toFixed(2)).join(' ')}`);
