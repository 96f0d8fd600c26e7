// Read-only unless enabled: with `controls: false` every POST to a control
// endpoint is refused (403) and the page shows no buttons; with
// `controls: true` the Trigger button publishes a CellTrigger that the cell
// (here the test_cell_cycle stand-in) answers with the same request_id.
import { hmiUrl, check, finish, waitFor, writeGraph, Graph, onExit, readEvents } from './lib.mjs';
import { launch } from './browser.mjs';

let graph = new Graph(writeGraph('controls_off.yaml', { CONTROLS: 'false' })).start();
const browser = await launch();
onExit(async () => { await browser.close(); await graph.kill(); });

await waitFor('the HMI server', async () => (await fetch(hmiUrl + 'healthz').catch(() => null))?.ok, 60000);
for (const p of ['api/trigger', 'api/reset', 'api/anything', 'api/', 'events', '']) {
  const r = await fetch(hmiUrl + p, { method: 'POST', body: '' });
  check(r.status === 403, `controls: false: POST /${p} refused (HTTP ${r.status})`);
}
const page = await browser.context.newPage();
await page.goto(hmiUrl);
await page.waitForSelector('#conn.ok', { timeout: 20000 });
check(await page.isHidden('#controls'), 'controls: false: the page shows no buttons');
await graph.kill('SIGTERM');

graph = new Graph(writeGraph('controls_on.yaml', { CONTROLS: 'true' })).start();
await waitFor('the HMI server', async () => (await fetch(hmiUrl + 'healthz').catch(() => null))?.ok, 60000);
const events = {};
const abort = new AbortController();
readEvents(hmiUrl + 'events', events, abort.signal).catch(() => {});
await page.goto(hmiUrl);
await page.waitForSelector('#conn.ok', { timeout: 20000 });
check(await page.isVisible('#btn-trigger'), 'controls: true: the Trigger button shows');
// The trigger reaches the cell once its reader has matched; press until answered.
const answer = await waitFor('the cell to answer the trigger', async () => {
  await page.click('#btn-trigger');
  return (events.cell || []).find((c) => c.state === 'WAIT_FRAME' && c.request_id > 0);
}, 30000, 1500);
check(answer.text === 'triggered', `the cell answered request ${answer.request_id}: ${answer.state}`);
const reset = await fetch(hmiUrl + 'api/reset', { method: 'POST', body: '' });
check(reset.status === 202, `controls: true: POST /api/reset accepted (HTTP ${reset.status})`);
const aborted = await waitFor('the reset', async () => (events.cell || []).find((c) => c.code_name === 'ABORTED'), 20000);
check(aborted.state === 'IDLE', 'the reset reached the cell (IDLE, ABORTED)');
abort.abort();
await browser.close();
await graph.kill('SIGTERM');
finish();
