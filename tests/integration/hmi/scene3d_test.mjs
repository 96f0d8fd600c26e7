// The demo's 3-D scene as a Foxglove client sees it: a browser page of ours
// (scene3d.html: a plain foxglove.websocket.v1 client and a canvas renderer;
// Lichtblick itself cannot be built or run here) subscribes to the bridge's
// derived foxglove.PointCloud, SceneUpdate and FrameTransforms and draws them;
// the screenshot is test_artefacts/hmi/hmi_3d.png (docs/hmi.md shows it).
import path from 'node:path';
import net from 'node:net';
import { fileURLToPath } from 'node:url';
import { env, wsUrl, check, finish, waitFor, writeGraph, Graph, onExit } from './lib.mjs';
import { launch } from './browser.mjs';

const graph = new Graph(writeGraph('scene3d.yaml', { RATE_HZ: 1 })).start();
const browser = await launch();
onExit(async () => { await browser.close(); await graph.kill(); });
await waitFor('the bridge to listen', () => new Promise((resolve) => {
  const s = net.connect(env.wsPort, '127.0.0.1', () => { s.end(); resolve(true); });
  s.on('error', () => resolve(false));
}), 60000);

const page = await browser.context.newPage();
const errors = [];
page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
page.on('pageerror', (e) => errors.push(String(e)));
const file = path.join(path.dirname(fileURLToPath(import.meta.url)), 'scene3d.html');
await page.goto('file://' + file + '?ws=' + encodeURIComponent(wsUrl));
const s = await waitFor('cloud, scene with cups and transform drawn', () => page.evaluate(() => {
  const st = window.scene3d;
  return st.drawn && st.cloud && st.tf && st.scene && st.scene.entities.some((e) => e.cylinders.length) ? st.counts : null;
}), 60000);
check(s.cloud > 0 && s.scene > 0 && s.tf > 0, `the page received cloud ${s.cloud}, scene ${s.scene}, tf ${s.tf}`);
await page.screenshot({ path: path.join(env.artefacts, 'hmi_3d.png') });
check(errors.length === 0, `no console error (${errors.join(' | ') || 'none'})`);
await browser.close();
await graph.kill('SIGTERM');
finish();
