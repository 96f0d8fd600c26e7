// Shared by the HMI tests: the demo cell graph from graph.yaml.in, started and
// killed as a real `vacgrasp run` process, and small waiting helpers.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

export const env = {
  exe: process.env.VACGRASP_EXE,
  source: process.env.VACGRASP_SOURCE_DIR,
  testPlugins: process.env.VACGRASP_TEST_PLUGIN_DIR,
  domain: process.env.HMI_DOMAIN,
  hmiPort: Number(process.env.HMI_PORT),
  wsPort: Number(process.env.WS_PORT),
  artefacts: process.env.HMI_ARTEFACTS,
};
export const hmiUrl = `http://127.0.0.1:${env.hmiPort}/`;
export const wsUrl = `ws://127.0.0.1:${env.wsPort}`;

let failures = 0;
export function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures++;
  return ok;
}
export function finish() {
  console.log(failures ? `${failures} check(s) failed` : 'all checks passed');
  process.exit(failures ? 1 : 0);
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
export async function waitFor(what, fn, timeoutMs = 30000, stepMs = 200) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    let v;
    try { v = await fn(); } catch (e) { v = undefined; }
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out after ${timeoutMs} ms waiting for ${what}`);
    await sleep(stepMs);
  }
}

// Writes the test graph; vars override the defaults.
export function writeGraph(name, vars = {}) {
  const v = { DOMAIN: env.domain, TEST_PLUGIN_DIR: env.testPlugins, SOURCE_DIR: env.source, RATE_HZ: 2,
              HMI_PORT: env.hmiPort, CONTROLS: 'false', WS_PORT: env.wsPort, WS_QUEUE_MB: 64, ...vars };
  let text = fs.readFileSync(new URL('./graph.yaml.in', import.meta.url), 'utf8');
  for (const [k, val] of Object.entries(v)) text = text.replaceAll(`@${k}@`, String(val));
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'vg-hmi-'));
  const file = path.join(dir, name);
  fs.writeFileSync(file, text);
  return file;
}

export class Graph {
  constructor(file) { this.file = file; this.proc = null; this.log = ''; }
  start() {
    this.proc = spawn(env.exe, ['run', this.file, '--duration', '170'], { stdio: ['ignore', 'pipe', 'pipe'] });
    const keep = (d) => { this.log += d.toString(); if (this.log.length > 200000) this.log = this.log.slice(-100000); };
    this.proc.stdout.on('data', keep);
    this.proc.stderr.on('data', keep);
    this.exited = new Promise((r) => this.proc.on('exit', (code, sig) => r({ code, sig })));
    return this;
  }
  async kill(signal = 'SIGKILL') {
    if (!this.proc) return;
    this.proc.kill(signal);
    await this.exited;
    this.proc = null;
  }
}

// GET that resolves to null instead of throwing while the server is down.
export async function get(url) {
  try { return await fetch(url); } catch (e) { return null; }
}

// Reads server-sent events from the HMI into `into` (name -> list of data objects).
export async function readEvents(url, into, signal) {
  const res = await fetch(url, { signal });
  const reader = res.body.getReader();
  const dec = new TextDecoder();
  let buf = '';
  for (;;) {
    const { value, done } = await reader.read();
    if (done) return;
    buf += dec.decode(value, { stream: true });
    let at;
    while ((at = buf.indexOf('\n\n')) >= 0) {
      const rec = buf.slice(0, at); buf = buf.slice(at + 2);
      const ev = /^event: (.*)$/m.exec(rec), data = /^data: (.*)$/m.exec(rec);
      if (ev && data) (into[ev[1]] ||= []).push(JSON.parse(data[1]));
    }
  }
}

export function onExit(fn) {
  const run = async () => { try { await fn(); } catch (e) { /* already failing */ } };
  process.on('uncaughtException', async (e) => { console.log('FAIL ' + (e.stack || e)); await run(); process.exit(1); });
  process.on('unhandledRejection', async (e) => { console.log('FAIL ' + (e.stack || e)); await run(); process.exit(1); });
}
