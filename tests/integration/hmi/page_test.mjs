// The operator page in a real browser against a running demo cell: it loads
// with no console error, shows every object of the frame with its cup marks,
// the pressure trace moves, a cycle's outcome appears, and after the graph
// is killed and restarted the page says so and reconnects. The screenshot is
// kept in test_artefacts/hmi/hmi_page.png (docs/hmi.md shows it).
import path from 'node:path';
import { env, hmiUrl, check, finish, waitFor, sleep, writeGraph, Graph, onExit } from './lib.mjs';
import { launch } from './browser.mjs';

const graph = new Graph(writeGraph('page.yaml', { RATE_HZ: 1 })).start();
const browser = await launch();
onExit(async () => { await browser.close(); await graph.kill(); });

const page = await browser.context.newPage();
const errors = [];
let outage = false;  // while the graph is down, failed requests are expected
page.on('console', (m) => { if (m.type() === 'error' && !outage) errors.push(m.text()); });
page.on('pageerror', (e) => errors.push(String(e)));
page.on('requestfailed', (r) => { if (!outage) errors.push('request failed: ' + r.url() + ' ' + r.failure()?.errorText); });

await waitFor('the HMI server', async () => (await fetch(hmiUrl + 'healthz').catch(() => null))?.ok, 60000);
await page.goto(hmiUrl);
await page.waitForSelector('#conn.ok', { timeout: 20000 });
check(true, 'the page connects (live)');

// Every object of the frame, with its cup marks.
const view = await waitFor('objects, grasps and an image drawn', async () => {
  const s = await page.evaluate(() => ({
    frames: window.hmi.frames, image: !!window.hmi.image, drawn: window.hmi.drawn, scene: window.hmi.scene,
    items: [...document.querySelectorAll('#objects li')].map((li) => ({ id: Number(li.dataset.objectId), cups: Number(li.dataset.cups) })),
    rows: [...document.querySelectorAll('#grasps tbody tr')].length,
  }));
  return s.image && s.scene && s.scene.objects.length && s.scene.grasps.length && s.drawn.cups > 0 ? s : null;
}, 60000);
const feasible = view.scene.grasps.length;
check(view.scene.objects.length === 3, `the scene has the demo's 3 objects (got ${view.scene.objects.length})`);
check(view.drawn.objects === view.scene.objects.length, `every object's outline is drawn (${view.drawn.objects} of ${view.scene.objects.length})`);
check(view.items.length === view.scene.objects.length, `every object is listed with its id (${view.items.map((i) => '#' + i.id).join(' ')})`);
check(view.drawn.cups === 2 * feasible && feasible > 0, `two cup marks per feasible grasp drawn (${view.drawn.cups} marks, ${feasible} grasps)`);
for (const g of view.scene.grasps) {
  const item = view.items.find((i) => i.id === g.object_id);
  check(item && item.cups === 2, `object #${g.object_id} shows its 2 cups`);
  for (const c of g.cups) check(c.u >= 0 && c.u < view.scene.width && c.v >= 0 && c.v < view.scene.height, `cup of #${g.object_id} inside the image (${c.u}, ${c.v})`);
}
check(view.rows === view.scene.objects.length, `the grasp table ranks every object (${view.rows} rows)`);

// The pressure trace moves.
const trace0 = await page.evaluate(() => Number(document.getElementById('trace').dataset.newest));
await sleep(2500);
const trace1 = await page.evaluate(() => Number(document.getElementById('trace').dataset.newest));
check(trace1 > trace0, `the pressure trace moves (newest sample ${trace0.toFixed(2)} -> ${trace1.toFixed(2)} s)`);

// A cycle's outcome appears.
const outcome = await waitFor('a pick outcome', async () => page.evaluate(() => {
  const li = document.querySelector('#outcomes li');
  return li ? { text: li.textContent, code: li.dataset.code } : null;
}), 30000);
check(/job \d+ (DONE|FAILED)/.test(outcome.text), `an outcome is listed with its code: "${outcome.text}"`);
check(Number(await page.textContent('#picks-ok')) >= 1, 'the success count counts');
await sleep(1500);  // let the health panel fill
await page.screenshot({ path: path.join(env.artefacts, 'hmi_page.png') });
check(errors.length === 0, `no console error while live (${errors.join(' | ') || 'none'})`);

// Kill the graph: the page says so; restart it: the page reconnects by itself.
const framesBefore = await page.evaluate(() => window.hmi.frames);
outage = true;
await graph.kill('SIGKILL');
await page.waitForSelector('#conn.bad', { timeout: 15000 });
check(/lost/.test(await page.textContent('#conn')), `a lost connection is shown: "${await page.textContent('#conn')}"`);
graph.start();
await page.waitForSelector('#conn.ok', { timeout: 60000 });
outage = false;
const after = await waitFor('frames after the restart', async () => {
  const f = await page.evaluate(() => ({ frames: window.hmi.frames, reconnects: window.hmi.reconnects, seq: window.hmi.scene?.frame_seq }));
  return f.frames > framesBefore + 1 ? f : null;
}, 60000);
check(after.reconnects >= 1, `the page reconnected to the restarted graph (${after.reconnects} retries, frames ${framesBefore} -> ${after.frames})`);
check(errors.length === 0, `no console error after the reconnect (${errors.join(' | ') || 'none'})`);

await browser.close();
await graph.kill('SIGTERM');
finish();
