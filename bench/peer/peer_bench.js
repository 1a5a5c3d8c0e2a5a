// peer_bench.js — lucent's exact build against csg.js's BSP build on the same meshes, in one run
// (scripts/bench --peer). For each mesh the two alternate, --reps times each (lucent_build_bench --mesh,
// one child process per build; then csg_bench.js in its own Node process), and the medians of the
// build times are compared; the growths do not vary between repetitions. One line per mesh:
//
//   NAME: N tris; lucent T1 ms growth G1; csg.js T2 ms growth G2; ratio T2/T1 = R
//
// and one CSV row per mesh. Both times are the tree build alone (reading, converting and writing
// excluded); lucent's is BuildStats' wall time with --threads threads, csg.js's is one thread (Node).
//
// usage: node peer_bench.js --bench EXE --csg DIR [--reps K] [--threads N] [--max-seconds S]
//                           [--csv FILE] MESH...
'use strict';

const childProcess = require('child_process');
const fs = require('fs');
const os = require('os');
const path = require('path');

function fail(message) {
  process.stderr.write('peer_bench.js: ' + message + '\n');
  process.exit(1);
}

function parseArgs(argv) {
  const opt = { bench: null, csg: null, reps: 5, threads: 0, maxSeconds: 600, csv: 'out/bench/peer.csv', meshes: [] };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) fail(a + ' needs a value');
      return argv[++i];
    };
    const count = (min) => {
      const v = value(), x = Number(v);
      if (!Number.isInteger(x) || x < min) fail(a + ': expected a whole number >= ' + min + ', got ' + v);
      return x;
    };
    if (a === '--bench') opt.bench = value();
    else if (a === '--csg') opt.csg = value();
    else if (a === '--reps') opt.reps = count(1);
    else if (a === '--threads') opt.threads = count(0);
    else if (a === '--max-seconds') opt.maxSeconds = count(1);
    else if (a === '--csv') opt.csv = value();
    else if (a.startsWith('--')) fail('unknown option ' + a);
    else opt.meshes.push(a);
  }
  if (!opt.bench || !opt.csg || opt.meshes.length === 0)
    fail('usage: node peer_bench.js --bench EXE --csg DIR [--reps K] [--threads N] [--max-seconds S] [--csv FILE] MESH...');
  return opt;
}

// The fields of one CSV line (quoted fields may hold commas and doubled quotes).
function csvFields(line) {
  const fields = [];
  let field = '', quoted = false;
  for (let i = 0; i < line.length; ++i) {
    const ch = line[i];
    if (quoted) {
      if (ch === '"' && line[i + 1] === '"') field += '"', ++i;
      else if (ch === '"') quoted = false;
      else field += ch;
    } else if (ch === '"') quoted = true;
    else if (ch === ',') fields.push(field), (field = '');
    else field += ch;
  }
  fields.push(field);
  return fields;
}

// One exact build by lucent_build_bench (its own child process, peak RSS and --max-seconds included).
function runLucent(opt, mesh, scratch) {
  fs.rmSync(scratch, { force: true });
  const r = childProcess.spawnSync(opt.bench, ['--mesh', mesh, '--csv', scratch, '--threads', String(opt.threads),
    '--max-seconds', String(opt.maxSeconds)], { encoding: 'utf8' });
  if (r.error) fail(opt.bench + ': ' + r.error.message);
  const lines = fs.existsSync(scratch) ? fs.readFileSync(scratch, 'utf8').trim().split('\n') : [];
  if (lines.length !== 2) fail(opt.bench + ' wrote no result for ' + mesh + ':\n' + r.stdout + r.stderr);
  const header = csvFields(lines[0]), fields = csvFields(lines[1]);
  const row = {};
  header.forEach((name, k) => (row[name] = fields[k]));
  if (row.status !== 'ok') return { ok: false, why: 'lucent: ' + row.status + ' ' + row.message };
  return { ok: true, input: Number(row.input_triangles), growth: Number(row.growth), ms: Number(row.build_ms) };
}

// One csg.js build in its own Node process. csg.js builds and walks its tree recursively, one stack frame
// per level: the process gets an unlimited stack (ulimit) and V8 a matching stack limit.
function runCsg(opt, mesh) {
  const script = path.join(__dirname, 'csg_bench.js');
  const r = childProcess.spawnSync('bash', ['-c', 'ulimit -s unlimited && exec "$@"', 'csg', process.execPath,
    '--stack-size=1000000', '--max-old-space-size=' + Math.floor(os.totalmem() / 2 ** 21), script, '--csg', opt.csg,
    mesh], { encoding: 'utf8', timeout: 1000 * opt.maxSeconds, maxBuffer: 1 << 20 });
  if (r.error && r.error.code === 'ETIMEDOUT') return { ok: false, why: 'csg.js timed out after ' + opt.maxSeconds + ' s' };
  if (r.status !== 0) return { ok: false, why: 'csg.js failed (' + (r.signal || 'exit ' + r.status) + '): ' + r.stderr.trim() };
  const out = JSON.parse(r.stdout);
  // A BSP that split anything has more triangles than it was given; fewer would mean lost polygons.
  if (out.triangles < out.input_triangles) fail(mesh + ': csg.js returned fewer triangles than its input');
  return { ok: true, input: out.input_triangles, growth: out.growth, ms: out.build_ms, depth: out.depth,
    polygons: out.polygons };
}

function median(values) {
  const v = values.slice().sort((a, b) => a - b);
  return v.length % 2 ? v[(v.length - 1) / 2] : 0.5 * (v[v.length / 2 - 1] + v[v.length / 2]);
}

function main() {
  const opt = parseArgs(process.argv.slice(2));
  fs.mkdirSync(path.dirname(path.resolve(opt.csv)), { recursive: true });
  const scratch = opt.csv + '.lucent-run.csv';
  const rows = ['mesh,file,input_triangles,csg_input_triangles,reps,lucent_threads,lucent_ms,lucent_growth,' +
    'csg_ms,csg_growth,csg_polygons,csg_depth,ratio,status'];
  console.log('peer: lucent exact build (' + (opt.threads || 'all') + ' threads, ' + os.cpus().length +
    ' cores) against csg.js (npm csg, Node ' + process.version + ', one thread), median of ' + opt.reps +
    ' alternating runs each');
  for (const mesh of opt.meshes) {
    const name = path.basename(mesh).replace(/\.[^.]*$/, '');
    const lucent = [], csg = [];
    let why = '';
    for (let k = 0; k < opt.reps && !why; ++k) {
      const a = runLucent(opt, mesh, scratch);
      if (!a.ok) why = a.why;
      else lucent.push(a);
      const b = runCsg(opt, mesh);
      if (!b.ok) why = why || b.why;
      else csg.push(b);
    }
    const l = lucent[0], c = csg[0];
    const t1 = lucent.length ? median(lucent.map((x) => x.ms)) : NaN;
    const t2 = csg.length ? median(csg.map((x) => x.ms)) : NaN;
    let line = name + ': ' + (l ? l.input : c ? c.input : '?') + ' tris';
    if (l && c && l.input !== c.input) line += ' (csg.js read ' + c.input + ')';
    line += '; lucent ' + (l ? t1.toFixed(1) + ' ms growth ' + l.growth.toFixed(3) : 'n/a');
    line += '; csg.js ' + (c ? t2.toFixed(1) + ' ms growth ' + c.growth.toFixed(3) : 'n/a');
    line += '; ratio T2/T1 = ' + (l && c ? (t2 / t1).toFixed(2) : 'n/a');
    if (why) line += ' (' + why + ')';
    console.log(line);
    const q = (s) => '"' + String(s).replace(/"/g, '""') + '"';
    rows.push([q(name), q(mesh), l ? l.input : '', c ? c.input : '', opt.reps, opt.threads, l ? t1 : '',
      l ? l.growth : '', c ? t2 : '', c ? c.growth : '', c ? c.polygons : '', c ? c.depth : '',
      l && c ? t2 / t1 : '', q(why || 'ok')].join(','));
    fs.writeFileSync(opt.csv, rows.join('\n') + '\n');  // a row per finished mesh
  }
  fs.rmSync(scratch, { force: true });
  console.log('peer: wrote ' + path.resolve(opt.csv));
}

main();
