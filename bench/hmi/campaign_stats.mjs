// bench/hmi: the statistics of a campaign of short alternating runs (campaign.sh):
// every command's latency pooled per variant, and a bootstrap over the runs
// (blocks = the base/both pairs, so that drift of the machine's load, which hits
// both runs of a pair, stays paired) for the 95 % interval of the difference of
// each quantile. Also what the spread between identical runs is made of.
// Usage: node campaign_stats.mjs RAW.jsonl... [--variant both] [--boot 2000] [--runs]
//   RAW: the lines hmi_bench.mjs appends with VG_BENCH_RAW (one per run).
import fs from 'node:fs';

const args = process.argv.slice(2).filter((a) => a !== '--runs');
const opt = (name, dflt) => { const i = args.indexOf(name); if (i < 0) return dflt; const v = args[i + 1]; args.splice(i, 2); return v; };
const OTHER = opt('--variant', 'both'), BOOT = Number(opt('--boot', 2000));
const runs = args.flatMap((f) => fs.readFileSync(f, 'utf8').split('\n').filter((l) => l.startsWith('{')).map((l) => JSON.parse(l)));
if (!runs.length) { console.error('campaign_stats: no runs in ' + args.join(' ')); process.exit(1); }

// The fields of a command (hmi_bench.mjs, VG_BENCH_RAW).
const F = { t: 0, perc: 1, plan: 2, perception_ms: 3, solve: 4, e2e: 5, n: 6 };
const METRICS = {
  'objects -> grasps (the criterion)': (c) => c[F.plan],
  'cloud -> grasps': (c) => c[F.e2e],
  'cloud -> objects': (c) => c[F.perc],
  'cloud -> perception starts (wait)': (c) => (c[F.perc] === null ? null : c[F.perc] - c[F.perception_ms]),
};
const QS = [0.5, 0.9, 0.99];

// A deterministic generator, so the intervals are reproducible from the raw file.
let seed = 12345;
const rand = () => { seed = (seed * 1103515245 + 12345) % 2147483648; return seed / 2147483648; };
const quantile = (sorted, q) => sorted[Math.min(sorted.length - 1, Math.max(0, Math.ceil(q * sorted.length) - 1))];
const sortedOf = (arrays) => { const n = arrays.reduce((a, x) => a + x.length, 0); const out = new Float64Array(n); let k = 0; for (const a of arrays) { out.set(a, k); k += a.length; } return out.sort(); };
const values = (run, f) => Float64Array.from(run.cmds.map(f).filter((x) => x !== null && Number.isFinite(x)));
const mean = (v) => v.reduce((a, x) => a + x, 0) / v.length;
const sd = (v) => { const m = mean(v); return Math.sqrt(v.reduce((a, x) => a + (x - m) ** 2, 0) / Math.max(1, v.length - 1)); };
const f2 = (x) => (Number.isFinite(x) ? x.toFixed(2) : 'n/a');
const f1 = (x) => (Number.isFinite(x) ? x.toFixed(1) : 'n/a');

// Pairs: a base run and an OTHER run of the same chunk and pair index.
const key = (r) => `${r.chunk}/${r.pair}`;
const pairs = [];
for (const k of [...new Set(runs.map(key))]) {
  const b = runs.find((r) => key(r) === k && r.variant === 'base'), x = runs.find((r) => key(r) === k && r.variant === OTHER);
  if (b && x) pairs.push({ k, b, x });
}
const loads = runs.map((r) => r.load[0]);
console.log(`campaign: ${runs.length} runs, ${pairs.length} base/${OTHER} pairs, chunks ${[...new Set(runs.map((r) => r.chunk))].join(' ')}, ` +
            `rate ${[...new Set(runs.map((r) => r.rate))].join(',')} Hz, windows ${f1(mean(runs.map((r) => r.window_s)))} s, ` +
            `load average (1 min) ${f1(Math.min(...loads))} .. ${f1(Math.max(...loads))}, bootstrap ${BOOT} resamples of the pairs`);
const count = (rs) => rs.reduce((a, r) => a + r.cmds.length, 0);
console.log(`commands: base ${count(pairs.map((p) => p.b))}, ${OTHER} ${count(pairs.map((p) => p.x))}\n`);

// The difference of the pooled quantiles, with its pair-block bootstrap interval.
function compare(name, f, A, B) {
  const a = A.map((r) => values(r, f)), b = B.map((r) => values(r, f));
  const sa = sortedOf(a), sb = sortedOf(b);
  const d0 = QS.map((q) => quantile(sb, q) - quantile(sa, q));
  const boot = QS.map(() => []);
  for (let i = 0; i < BOOT; ++i) {
    const pick = A.map(() => Math.floor(rand() * A.length));
    const ra = sortedOf(pick.map((j) => a[j])), rb = sortedOf(pick.map((j) => b[j]));
    QS.forEach((q, k) => boot[k].push(quantile(rb, q) - quantile(ra, q)));
  }
  return QS.map((q, k) => {
    const s = boot[k].sort((x, y) => x - y);
    return { q, a: quantile(sa, q), b: quantile(sb, q), d: d0[k], lo: s[Math.floor(0.025 * s.length)], hi: s[Math.ceil(0.975 * s.length) - 1] };
  });
}

console.log(`| latency | quantile | base ms | ${OTHER} ms | ${OTHER} - base ms | 95 % interval (pair bootstrap) |\n|---|---|---|---|---|---|`);
for (const [name, f] of Object.entries(METRICS)) {
  for (const r of compare(name, f, pairs.map((p) => p.b), pairs.map((p) => p.x))) {
    console.log(`| ${name} | p${r.q * 100} | ${f2(r.a)} | ${f2(r.b)} | **${f2(r.d)}** | ${f2(r.lo)} .. ${f2(r.hi)} |`);
  }
}

// The method against itself: base runs of even pairs against base runs of odd
// pairs (no difference by construction): the interval shows the resolution.
const even = pairs.filter((_, i) => i % 2 === 0).map((p) => p.b), odd = pairs.filter((_, i) => i % 2 === 1).map((p) => p.b);
const m = Math.min(even.length, odd.length);
if (m >= 2) {
  console.log(`\nA/A check, base of even pairs against base of odd pairs (${m} + ${m} runs; true difference 0):`);
  for (const r of compare('aa', METRICS['objects -> grasps (the criterion)'], even.slice(0, m), odd.slice(0, m))) {
    console.log(`  objects -> grasps p${r.q * 100}: ${f2(r.d)} ms, 95 % interval ${f2(r.lo)} .. ${f2(r.hi)}`);
  }
}

// What the spread between identical runs is made of: the p99 of each base run,
// its sd between runs, and the sd that sampling alone gives a p99 of a run of
// that many commands (bootstrap inside each run, then averaged).
console.log('\nWhere the run-to-run spread of the p99 comes from (base runs):');
const plan = METRICS['objects -> grasps (the criterion)'];
for (const v of ['base', OTHER]) {
  const rs = runs.filter((r) => r.variant === v);
  const p99 = rs.map((r) => quantile(values(r, plan).sort(), 0.99));
  const within = rs.map((r) => {
    const x = values(r, plan), bs = [];
    for (let i = 0; i < 200; ++i) { const y = new Float64Array(x.length); for (let j = 0; j < x.length; ++j) y[j] = x[Math.floor(rand() * x.length)]; bs.push(quantile(y.sort(), 0.99)); }
    return sd(bs);
  });
  const n = mean(rs.map((r) => values(r, plan).length));
  const ld = rs.map((r) => r.load[0]);
  const corr = (u, w) => { const mu = mean(u), mw = mean(w); let s = 0, su = 0, sw = 0; for (let i = 0; i < u.length; ++i) { s += (u[i] - mu) * (w[i] - mw); su += (u[i] - mu) ** 2; sw += (w[i] - mw) ** 2; } return s / Math.sqrt(su * sw); };
  console.log(`  ${v}: ${rs.length} runs of ~${n.toFixed(0)} commands: per-run p99 ${f1(mean(p99))} ms, sd between runs ${f2(sd(p99))} ms; ` +
              `sd from sampling alone (bootstrap inside a run) ${f2(mean(within))} ms; correlation of the run's p99 with its load average ${f2(corr(p99, ld))}`);
  // Who else used the cores in the window (/proc/stat less the cell and the bench's node
  // process; the two echo processes are in it): at normal priority, and niced.
  const withM = rs.map((r, i) => ({ r, p: p99[i] })).filter((x) => x.r.machine);
  if (withM.length >= 3) {
    const others = withM.map((x) => x.r.machine.user + x.r.machine.system + x.r.machine.irq - x.r.cpu - x.r.bench_cpu);
    const niced = withM.map((x) => x.r.machine.nice), idle = withM.map((x) => x.r.machine.idle), ps = withM.map((x) => x.p);
    console.log(`    other processes at normal priority ${f1(mean(others))} % of a core (${f1(Math.min(...others))} .. ${f1(Math.max(...others))}), ` +
                `correlation with the run's p99 ${f2(corr(ps, others))}; niced ${f1(mean(niced))} % (${f1(Math.min(...niced))} .. ${f1(Math.max(...niced))}), ` +
                `correlation ${f2(corr(ps, niced))}; idle ${f1(mean(idle))} % of a core, correlation ${f2(corr(ps, idle))} (${withM.length} runs)`);
  }
}

// Variance reduced at its source, statistically: the other processes' CPU at
// normal priority in a run's window (/proc/stat less the cell and the bench's
// node) explains much of a run's p99; the per-pair difference of the runs' p99,
// adjusted by the slope fitted on all runs (within variant), with a t interval.
{
  const others = (r) => r.machine.user + r.machine.system + r.machine.irq - r.cpu - r.bench_cpu;
  const ps = pairs.filter((p) => p.b.machine && p.x.machine);
  if (ps.length >= 4) {
    const p99 = (r) => quantile(values(r, plan).sort(), 0.99);
    const pts = [];
    for (const v of ['b', 'x']) {
      const ys = ps.map((p) => p99(p[v])), xs = ps.map((p) => others(p[v])), my = mean(ys), mx = mean(xs);
      ys.forEach((y, i) => pts.push([xs[i] - mx, y - my]));
    }
    const slope = pts.reduce((a, [x, y]) => a + x * y, 0) / pts.reduce((a, [x]) => a + x * x, 0);
    const raw = ps.map((p) => p99(p.x) - p99(p.b));
    const adj = ps.map((p, i) => raw[i] - slope * (others(p.x) - others(p.b)));
    // t(0.975, n - 1) for small n; 1.96 beyond the table.
    const T = [12.71, 4.30, 3.18, 2.78, 2.57, 2.45, 2.36, 2.31, 2.26, 2.23, 2.20, 2.18, 2.16, 2.14, 2.13, 2.12, 2.11, 2.10, 2.09, 2.09, 2.08, 2.07, 2.07, 2.06, 2.06, 2.06, 2.05, 2.05, 2.05, 2.04];
    const t = T[ps.length - 2] || 1.96;
    const show = (d) => `${f2(mean(d))} ms (sd ${f2(sd(d))}, 95 % t interval ${f2(mean(d) - t * sd(d) / Math.sqrt(d.length))} .. ${f2(mean(d) + t * sd(d) / Math.sqrt(d.length))})`;
    console.log(`\nPer-pair difference of the runs' objects -> grasps p99 (${ps.length} pairs with the machine's CPU recorded): raw ${show(raw)}; ` +
                `adjusted for the other processes' CPU at normal priority (slope ${f2(slope)} ms per % of a core) ${show(adj)}`);
  }
}

// The tail's make-up: the commands above the pooled p99 of objects -> grasps
// against all, per stage (solve_ms is the solver's compute, summed over grasps).
console.log('\nThe tail (commands at or above the pooled p99 of objects -> grasps) against all commands, means in ms:');
console.log('| variant | set | commands | cloud -> perception starts | perception_ms | objects -> grasps | solve_ms (sum) | grasps per command |\n|---|---|---|---|---|---|---|---|');
for (const v of ['base', OTHER]) {
  const cs = runs.filter((r) => r.variant === v).flatMap((r) => r.cmds).filter((c) => c[F.plan] !== null);
  const cut = quantile(Float64Array.from(cs.map((c) => c[F.plan])).sort(), 0.99);
  for (const [set, sel] of [['all', cs], ['tail', cs.filter((c) => c[F.plan] >= cut)]]) {
    const mm = (f) => f1(mean(sel.map(f)));
    console.log(`| ${v} | ${set} | ${sel.length} | ${mm((c) => c[F.perc] - c[F.perception_ms])} | ${mm((c) => c[F.perception_ms])} | ${mm((c) => c[F.plan])} | ${mm((c) => c[F.solve])} | ${mm((c) => c[F.n])} |`);
  }
}

// CPU per thread group, % of one core, mean over the runs of each variant.
const groups = [...new Set(runs.flatMap((r) => Object.keys(r.threads)))].sort();
console.log(`\nCPU per thread group, % of one core (mean over the runs; "bench node" = the clients and the echoes' parsing, another process):\n| variant | process | ${groups.join(' | ')} | bench node |\n|---|---|${groups.map(() => '---').join('|')}|---|`);
for (const v of ['base', OTHER]) {
  const rs = runs.filter((r) => r.variant === v);
  const bench = rs.filter((r) => r.bench_cpu !== undefined).map((r) => r.bench_cpu);
  console.log(`| ${v} | ${f1(mean(rs.map((r) => r.cpu)))} | ${groups.map((g) => f1(mean(rs.map((r) => r.threads[g] || 0)))).join(' | ')} | ${bench.length ? f1(mean(bench)) : 'n/a'} |`);
}

// Per run, in campaign order (with --runs).
if (process.argv.includes('--runs')) {
  console.log('\n| chunk/pair | variant | commands | objects -> grasps p50 / p99 ms | others at normal priority, % of a core | niced | load (1 min) |\n|---|---|---|---|---|---|---|');
  for (const r of runs) {
    const x = values(r, plan).sort();
    const oth = r.machine ? f1(r.machine.user + r.machine.system + r.machine.irq - r.cpu - r.bench_cpu) : 'n/a';
    console.log(`| ${key(r)} | ${r.variant} | ${r.cmds.length} | ${f1(quantile(x, 0.5))} / ${f1(quantile(x, 0.99))} | ${oth} | ${r.machine ? f1(r.machine.nice) : 'n/a'} | ${f1(r.load[0])} |`);
  }
}
