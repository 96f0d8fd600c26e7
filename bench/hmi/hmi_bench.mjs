// bench/hmi: what the operator page and the Foxglove bridge cost the demo cell.
// Runs of the same cell at RATE Hz for SECONDS each, in the order VARIANTS
// names them (repeated PAIRS times, so base and both alternate: A/B/A/B):
//   base      neither component
//   both      hmi_web with one page client (reads the event stream, fetches
//             every announced frame, as the page does) AND foxglove_bridge with
//             one client subscribed to the derived cloud, scene and tf and the
//             raw grasps, gripper status and health (a 3-D panel and a plot)
//   hmi, foxglove   one of the two, with its client
//   The viewers run with `cpu_priority: idle`, as the shipped graphs have them;
//   a suffix picks another: both-normal (as before cpu_priority existed),
//   both-background, hmi-normal, ...
// Prints, per run: the cloud->GraspCommand and objects->GraspCommand latency
// (p50, p99; stamps of an independent `vacgrasp topic echo`), the commands
// planned, the process's CPU and the CPU of each thread group by name (the
// runtime names a component's callback thread after its id; hmi_web's server
// threads are "hmi_web http", the bridge's socket thread "foxglove ws"), % of
// one core; then, per base/both pair, the p99 differences and their spread.
// Usage: node hmi_bench.mjs VACGRASP SOURCE_DIR [RATE] [SECONDS] [PAIRS] [VARIANTS]
//   VARIANTS: comma-separated, default base,both. Environment: VG_BENCH_DOMAIN
//   (DDS domain, default 19), VG_BENCH_HMI_PORT (18099), VG_BENCH_WS_PORT (18799),
//   VG_BENCH_WARMUP_S (8: from start to the clients), VG_BENCH_DISCOVERY_S (5: from
//   the clients and echoes to the window), VG_BENCH_RAW (a file: one JSON line per
//   run appended, with every command of the window, for campaign_stats.mjs),
//   VG_BENCH_CHUNK (a label for those lines: which locked run they came from),
//   VG_BENCH_WRAP (a command to run the cell under, e.g. valgrind), VG_BENCH_DURING
//   (a command run during each window, e.g. perf sched record: sched_delay.sh).
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import WebSocket from 'ws';
import wsProtocol from '@foxglove/ws-protocol';
const { FoxgloveClient } = wsProtocol;

const [exe, src, rateArg, secondsArg, pairsArg, variantsArg] = process.argv.slice(2);
const RATE = Number(rateArg || 30), SECONDS = Number(secondsArg || 30);
const WARMUP_S = Number(process.env.VG_BENCH_WARMUP_S || 8), DISCOVERY_S = Number(process.env.VG_BENCH_DISCOVERY_S || 5);
const RAW = process.env.VG_BENCH_RAW || '', CHUNK = process.env.VG_BENCH_CHUNK || '';
// A command that the cell runs under (space-separated), e.g. valgrind.
const WRAP = (process.env.VG_BENCH_WRAP || '').split(' ').filter((x) => x);
// A command run during each window (space-separated; {pid}, {variant}, {pair}, {seconds} replaced), e.g. perf sched record.
const DURING = (process.env.VG_BENCH_DURING || '').split(' ').filter((x) => x);
const PAIRS = Number(pairsArg || 1), VARIANTS = (variantsArg || 'base,both').split(',');
const DOMAIN = Number(process.env.VG_BENCH_DOMAIN || 19);
const HMI_PORT = Number(process.env.VG_BENCH_HMI_PORT || 18099), WS_PORT = Number(process.env.VG_BENCH_WS_PORT || 18799);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const hz = 100;  // USER_HZ: the unit of utime and stime in /proc/PID/stat on Linux

const priorityOf = (v) => (v.includes('-') ? v.slice(v.indexOf('-') + 1) : 'idle');
const blocks = (priority) => ({
  hmi: `  - id: hmi
    plugin: hmi_web
    cpu_priority: ${priority}
    params: {port: ${HMI_PORT}}
    inputs:
      cloud: {topic: /camera/cloud, queue: {depth: 1, policy: latest}}
      objects: /vacgrasp/objects
      grasps: /vacgrasp/grasps
      gripper: {topic: /gripper/status, queue: {depth: 50, policy: latest}}
      cell: {topic: /cell/status, queue: {depth: 50, policy: latest}}
      health: /vacgrasp/health`,
  foxglove: `  - {id: foxglove, plugin: foxglove_bridge, cpu_priority: ${priority}, params: {port: ${WS_PORT}}}`,
});

function graph(variant) {
  let t = fs.readFileSync(new URL('./cell.yaml.in', import.meta.url), 'utf8');
  t = t.replaceAll('@SRC@', src).replaceAll('@RATE@', String(RATE)).replaceAll('@DOMAIN@', String(DOMAIN));
  const b = blocks(priorityOf(variant));
  t = t.replaceAll('@HMI@', hasHmi(variant) ? b.hmi : '').replaceAll('@FOXGLOVE@', hasFox(variant) ? b.foxglove : '');
  const f = path.join(fs.mkdtempSync(path.join(os.tmpdir(), 'vg-hmi-bench-')), `${variant}.yaml`);
  fs.writeFileSync(f, t);
  return f;
}

const kindOf = (v) => v.split('-')[0];
const hasHmi = (v) => kindOf(v) === 'hmi' || kindOf(v) === 'both';
const hasFox = (v) => kindOf(v) === 'foxglove' || kindOf(v) === 'both';

function statTicks(file) {
  const s = fs.readFileSync(file, 'utf8');
  const f = s.slice(s.lastIndexOf(')') + 2).split(' ');
  return Number(f[11]) + Number(f[12]);  // utime + stime
}
const cpuTicks = (pid) => statTicks(`/proc/${pid}/stat`);
// The machine's ticks (/proc/stat "cpu" line): user (nice 0), nice (niced user), system, idle, iowait, irq, softirq, steal.
const machineTicks = () => fs.readFileSync('/proc/stat', 'utf8').split('\n')[0].trim().split(/\s+/).slice(1, 9).map(Number);
// "name: policy/nice" of every thread not at SCHED_OTHER nice 0 (cpu_priority: idle is SCHED_IDLE = 5, nice 19).
function lowered(pid) {
  const out = new Set();
  for (const tid of fs.readdirSync(`/proc/${pid}/task`)) {
    try {
      const name = fs.readFileSync(`/proc/${pid}/task/${tid}/comm`, 'utf8').trim();
      const s = fs.readFileSync(`/proc/${pid}/task/${tid}/stat`, 'utf8');
      const f = s.slice(s.lastIndexOf(')') + 2).split(' ');
      if (f[38] !== '0' || f[16] !== '0') out.add(`${name}: policy ${f[38]} nice ${f[16]}`);
    } catch (e) { /* the thread ended */ }
  }
  return [...out].sort().join(', ');
}

// utime + stime per thread id, with the thread's name (threads that end in the
// window lose their ticks: the component threads all live for the whole run).
function threadTicks(pid) {
  const out = new Map();
  for (const tid of fs.readdirSync(`/proc/${pid}/task`)) {
    try {
      const name = fs.readFileSync(`/proc/${pid}/task/${tid}/comm`, 'utf8').trim();
      out.set(tid, { name, ticks: statTicks(`/proc/${pid}/task/${tid}/stat`) });
    } catch (e) { /* the thread ended */ }
  }
  return out;
}
// % of a core per thread name over the window; unnamed threads (DDS, runtime) pooled.
function groupCpu(t0, t1, seconds, named) {
  const g = {};
  for (const [tid, b] of t1) {
    const a = t0.get(tid);
    const d = b.ticks - (a ? a.ticks : 0);
    const key = named.has(b.name) ? b.name : b.name.startsWith('plan-w') ? 'plan-w* (solver workers)' : 'other (DDS, runtime)';
    g[key] = (g[key] || 0) + (100 * d / hz) / seconds;
  }
  return g;
}

function echo(file, topic, seconds, into, maxElements = 1) {
  // maxElements: the grasps' echo prints every grasp (for their solve_ms), the objects' one.
  const p = spawn(exe, ['topic', 'echo', topic, '--graph', file, '--format', 'json', '--max-elements', String(maxElements),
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
  // The server may still be starting on a loaded machine: retry for 20 s.
  let res = null;
  for (let i = 0; !res; ++i) {
    try { res = await fetch(`http://127.0.0.1:${HMI_PORT}/events`); } catch (e) { if (i >= 40 || stop.done) throw e; await sleep(500); }
  }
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

const NAMED = new Set(['camera', 'perception', 'grasp_solver', 'gripper', 'hmi', 'hmi_web http', 'foxglove', 'foxglove ws']);
const runIndex = { pair: 0 };
const ns = (t) => t.sec * 1e9 + t.nanosec;
const pct = (v, q) => { if (!v.length) return NaN; const s = [...v].sort((a, b) => a - b); return s[Math.min(s.length - 1, Math.max(0, Math.ceil(q * s.length) - 1))]; };

async function run(variant) {
  const file = graph(variant);
  const log = fs.openSync(file + '.log', 'w');
  const runArgs = ['run', file, '--duration', String(WARMUP_S + SECONDS + 60)];
  const proc = WRAP.length ? spawn(WRAP[0], [...WRAP.slice(1), exe, ...runArgs], { stdio: ['ignore', log, log] })
                           : spawn(exe, runArgs, { stdio: ['ignore', log, log] });
  const exited = new Promise((r) => proc.on('exit', (code) => { if (code) console.log(`${variant}: vacgrasp run exited with ${code}: see ${file}.log`); r(); }));
  await sleep(WARMUP_S * 1000);
  const stop = { done: false };
  let page = null, fox = null;
  if (hasHmi(variant)) page = pageClient(stop).catch((e) => { console.log(`${variant}: the page client failed: ${e.message}`); return -2; });
  if (hasFox(variant)) fox = foxgloveClient();
  const grasps = [], objects = [];
  const echoes = Promise.all([echo(file, '/vacgrasp/grasps', SECONDS + DISCOVERY_S, grasps, 64), echo(file, '/vacgrasp/objects', SECONDS + DISCOVERY_S, objects)]);
  await sleep(DISCOVERY_S * 1000);  // the readers' discovery
  const c0 = cpuTicks(proc.pid), th0 = threadTicks(proc.pid), t0 = Date.now(), u0 = process.cpuUsage(), m0 = machineTicks();
  const during = DURING.length ? spawn(DURING[0], DURING.slice(1).map((a) => a.replaceAll('{pid}', String(proc.pid)).replaceAll('{variant}', variant)
    .replaceAll('{pair}', String(runIndex.pair)).replaceAll('{seconds}', String(SECONDS))), { stdio: ['ignore', 'ignore', 'inherit'] }) : null;
  const duringExit = during ? new Promise((r) => during.on('exit', r)) : null;
  await sleep(SECONDS * 1000);
  if (duringExit) await duringExit;
  const c1 = cpuTicks(proc.pid), th1 = threadTicks(proc.pid), t1 = Date.now(), u1 = process.cpuUsage(u0), m1 = machineTicks();
  // This node process: the clients and the parsing of the echoes (normal priority, on the same 2 cores).
  const benchCpu = (u1.user + u1.system) / 1e4 / ((t1 - t0) / 1000);
  // The whole machine over the window, % of one core: who else ran (at normal priority or niced).
  const m = m1.map((x, i) => (100 * (x - m0[i]) / hz) / ((t1 - t0) / 1000));
  const machine = { user: m[0], nice: m[1], system: m[2], idle: m[3], iowait: m[4], irq: m[5] + m[6], steal: m[7] };
  const low = lowered(proc.pid);
  await echoes;
  stop.done = true;
  const pageFrames = page ? await Promise.race([page, sleep(2000).then(() => -1)]) : 0;
  if (fox) fox.client.close();
  proc.kill('SIGTERM');
  await exited;
  const objStamp = new Map(objects.map((o) => [ns(o.header.source_stamp), ns(o.header.stamp)]));
  const e2e = grasps.map((g) => (ns(g.header.stamp) - ns(g.header.source_stamp)) / 1e6);
  const plan = grasps.filter((g) => objStamp.has(ns(g.header.source_stamp))).map((g) => (ns(g.header.stamp) - objStamp.get(ns(g.header.source_stamp))) / 1e6);
  if (RAW) {
    // Every command whose cloud was stamped inside the CPU window (stamps are the
    // system clock, as Date.now()), in ms: [cloud stamp from t0, cloud -> objects,
    // objects -> grasps, perception_ms (received to published), sum of the grasps'
    // solve_ms, cloud -> grasps, grasps in the command]; the objects fields are null
    // when the echo missed that sample.
    const objOf = new Map(objects.map((o) => [ns(o.header.source_stamp), o]));
    const cmds = [];
    for (const g of grasps) {
      const src = ns(g.header.source_stamp);
      if (src < t0 * 1e6 || src > t1 * 1e6) continue;
      const o = objOf.get(src);
      const solve = (g.grasps || []).reduce((a, x) => a + (x.solve_ms || 0), 0);
      cmds.push([(src - t0 * 1e6) / 1e6, o ? (ns(o.header.stamp) - src) / 1e6 : null, o ? (ns(g.header.stamp) - ns(o.header.stamp)) / 1e6 : null,
                 o ? o.perception_ms : null, solve, (ns(g.header.stamp) - src) / 1e6, (g.grasps || []).length]);
    }
    fs.appendFileSync(RAW, JSON.stringify({ chunk: CHUNK, pair: runIndex.pair, variant, rate: RATE, window_s: (t1 - t0) / 1000, t0,
      load: os.loadavg(), cpu: (100 * (c1 - c0) / hz) / ((t1 - t0) / 1000), threads: groupCpu(th0, th1, (t1 - t0) / 1000, NAMED), bench_cpu: benchCpu, machine, cmds }) + '\n');
  }
  const named = NAMED;
  const clients = [];
  if (page) clients.push(`page: ${pageFrames} frames fetched`);
  if (fox) clients.push(`foxglove: ${fox.stats.messages} msgs, ${(fox.stats.bytes / 1e6).toFixed(0)} MB`);
  return { variant, commands: grasps.length, e2e50: pct(e2e, 0.5), e2e99: pct(e2e, 0.99), plan50: pct(plan, 0.5), plan99: pct(plan, 0.99),
           cpu: (100 * (c1 - c0) / hz) / ((t1 - t0) / 1000), threads: groupCpu(th0, th1, (t1 - t0) / 1000, named),
           load: os.loadavg()[0], client: clients.join('; '), lowered: low, bench_cpu: benchCpu };
}

console.log(`hmi_bench: demo cell at ${RATE} Hz, ${SECONDS} s per run, ${PAIRS} x [${VARIANTS.join(', ')}], domain ${DOMAIN}, load average ${os.loadavg().map((l) => l.toFixed(2)).join(' ')}`);
const rows = [];
for (let k = 0; k < PAIRS; ++k) for (const v of VARIANTS) { runIndex.pair = k; const r = await run(v); r.pair = k; rows.push(r); console.log(JSON.stringify(r)); }
const f1 = (x) => (Number.isFinite(x) ? x.toFixed(1) : 'n/a');
console.log('| run | GraspCommands | cloud->grasps p50 / p99 ms | objects->grasps p50 / p99 ms | process CPU % of a core | load (1 min) | client |');
console.log('|---|---|---|---|---|---|---|');
for (const r of rows) console.log(`| ${r.pair + 1} ${r.variant} | ${r.commands} | ${f1(r.e2e50)} / ${f1(r.e2e99)} | ${f1(r.plan50)} / ${f1(r.plan99)} | ${f1(r.cpu)} | ${r.load.toFixed(1)} | ${r.client} |`);
const groups = [...new Set(rows.flatMap((r) => Object.keys(r.threads)))].sort();
console.log(`\nCPU per thread group, % of a core (mean over the runs of each variant):\n| variant | ${groups.join(' | ')} |\n|---|${groups.map(() => '---').join('|')}|`);
for (const v of VARIANTS) {
  const rs = rows.filter((r) => r.variant === v);
  console.log(`| ${v} | ${groups.map((g) => f1(rs.reduce((a, r) => a + (r.threads[g] || 0), 0) / rs.length)).join(' | ')} |`);
}
// Each non-base variant against the base run of its own pair.
const stats = (d) => { const m = d.reduce((a, x) => a + x, 0) / d.length; const sd = Math.sqrt(d.reduce((a, x) => a + (x - m) ** 2, 0) / Math.max(1, d.length - 1)); return { m, sd, min: Math.min(...d), max: Math.max(...d) }; };
for (const v of VARIANTS.filter((x) => x !== 'base')) {
  const dE = [], dP = [], dC = [];
  for (let k = 0; k < PAIRS; ++k) {
    const b = rows.find((r) => r.pair === k && r.variant === 'base'), x = rows.find((r) => r.pair === k && r.variant === v);
    if (!b || !x) continue;
    dE.push(x.e2e99 - b.e2e99); dP.push(x.plan99 - b.plan99); dC.push(x.cpu - b.cpu);
  }
  if (!dE.length) continue;
  const s1 = stats(dE), s2 = stats(dP), s3 = stats(dC);
  console.log(`${v} - base over ${dE.length} pair(s): cloud->grasps p99 ${f1(s1.m)} ms (sd ${f1(s1.sd)}, ${f1(s1.min)} .. ${f1(s1.max)}); ` +
              `objects->grasps p99 ${f1(s2.m)} ms (sd ${f1(s2.sd)}, ${f1(s2.min)} .. ${f1(s2.max)}); CPU ${f1(s3.m)} % of a core (${f1(s3.min)} .. ${f1(s3.max)})`);
}
const bases = rows.filter((r) => r.variant === 'base');
if (bases.length > 1) {
  const s = stats(bases.map((r) => r.e2e99));
  console.log(`base alone, run to run: cloud->grasps p99 ${f1(s.m)} ms, sd ${f1(s.sd)} (${f1(s.min)} .. ${f1(s.max)})`);
}
console.log(`load average at the end ${os.loadavg().map((l) => l.toFixed(2)).join(' ')}`);
