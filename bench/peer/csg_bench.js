// csg_bench.js — one build of csg.js's BSP tree (Evan Wallace's csg.js, npm `csg`) on a mesh file, as
// the peer of lucent's exact build in scripts/bench --peer (peer_bench.js runs it).
//
// usage: node csg_bench.js --csg DIR MESH     (DIR: the folder holding node_modules/csg)
//
// The mesh (.off or .obj) is read here the way lucent reads it as a bare mesh: every face
// fan-triangulated, all translucent, triangles whose corners are collinear (zero cross product) left out.
// Each triangle becomes a csg.js polygon, and `new CSG.Node(polygons)` builds the tree, which is the
// tree csg.js builds for each operand of union, subtract and intersect: the first polygon of each node
// is its splitting plane (no heuristic), and a polygon spanning it is cut in two (tolerance
// CSG.Plane.EPSILON = 1e-5, absolute). Only that build is timed; reading and converting are not.
// The output's size is counted as lucent counts its own: triangles to draw, each convex n-gon of the
// tree fan-triangulated into n - 2.
//
// Prints one JSON object: input_triangles, polygons, triangles, growth (triangles / input_triangles),
// nodes, depth, build_ms.
'use strict';

const fs = require('fs');
const path = require('path');

function fail(message) {
  process.stderr.write('csg_bench.js: ' + message + '\n');
  process.exit(1);
}

// Lines of a text mesh without comments and blank lines, each split into words.
function wordLines(file) {
  const text = fs.readFileSync(file, 'utf8');
  const lines = [];
  for (const raw of text.split('\n')) {
    const hash = raw.indexOf('#');
    const words = (hash >= 0 ? raw.slice(0, hash) : raw).trim().split(/\s+/);
    if (words[0] !== '') lines.push(words);
  }
  return lines;
}

function number(file, word) {
  const x = Number(word);
  if (!Number.isFinite(x)) fail(file + ': not a number: ' + word);
  return x;
}

// ASCII OFF (also COFF, NOFF, ...: extra vertex values and face colours are ignored). Faces as index lists.
function readOff(file) {
  const lines = wordLines(file);
  if (lines.length === 0 || !/OFF$/.test(lines[0][0])) fail(file + ': not an ASCII OFF file');
  let at = 0;
  let counts = lines[0].slice(1);
  if (counts.length === 0) counts = lines[++at];
  const nv = number(file, counts[0]), nf = number(file, counts[1]);
  const points = [], faces = [];
  for (let i = 0; i < nv; ++i) {
    const w = lines[++at];
    if (!w) fail(file + ': fewer vertices than its header says');
    points.push([number(file, w[0]), number(file, w[1]), number(file, w[2])]);
  }
  for (let i = 0; i < nf; ++i) {
    const w = lines[++at];
    if (!w) fail(file + ': fewer faces than its header says');
    const n = number(file, w[0]);
    faces.push(w.slice(1, 1 + n).map((x) => number(file, x)));
  }
  return { points, faces };
}

// OBJ: `v` and `f` lines (v, v/t, v//n, v/t/n; negative indices count back from the last vertex).
function readObj(file) {
  const points = [], faces = [];
  for (const w of wordLines(file)) {
    if (w[0] === 'v') points.push([number(file, w[1]), number(file, w[2]), number(file, w[3])]);
    else if (w[0] === 'f')
      faces.push(w.slice(1).map((corner) => {
        const i = number(file, corner.split('/')[0]);
        return i < 0 ? points.length + i : i - 1;
      }));
  }
  return { points, faces };
}

function main() {
  const args = process.argv.slice(2);
  let csgDir = null, mesh = null;
  for (let i = 0; i < args.length; ++i) {
    if (args[i] === '--csg') csgDir = args[++i];
    else if (mesh === null) mesh = args[i];
    else fail('unexpected argument ' + args[i]);
  }
  if (!csgDir || !mesh) fail('usage: node csg_bench.js --csg DIR MESH');
  const CSG = require(path.resolve(csgDir, 'node_modules', 'csg'));

  const ext = path.extname(mesh).toLowerCase();
  const { points, faces } = ext === '.off' ? readOff(mesh) : ext === '.obj' ? readObj(mesh) : fail(mesh + ': expected .off or .obj');
  const polygons = [];
  for (const face of faces) {
    for (const i of face) if (!(i >= 0 && i < points.length)) fail(mesh + ': face index ' + i + ' out of range');
    for (let k = 1; k + 1 < face.length; ++k) {
      const a = new CSG.Vector(points[face[0]]), b = new CSG.Vector(points[face[k]]),
        c = new CSG.Vector(points[face[k + 1]]);
      const n = b.minus(a).cross(c.minus(a));
      if (n.x === 0 && n.y === 0 && n.z === 0) continue;  // collinear corners: lucent drops these too
      const unit = n.unit();
      polygons.push(new CSG.Polygon([a, b, c].map((p) => new CSG.Vertex(p, unit))));
    }
  }
  if (polygons.length === 0) fail(mesh + ': no triangles');
  // As csg.js's own operations start: the solid's polygons, cloned, handed to a new tree.
  const input = CSG.fromPolygons(polygons).clone().polygons;

  const t0 = process.hrtime.bigint();
  const root = new CSG.Node(input);
  const buildMs = Number(process.hrtime.bigint() - t0) / 1e6;

  // Walk the tree without recursion (it can be deeper than the stack allows a recursive walk).
  let outPolygons = 0, triangles = 0, nodes = 0, depth = 0;
  const stack = [[root, 1]];
  while (stack.length) {
    const [node, d] = stack.pop();
    ++nodes;
    depth = Math.max(depth, d);
    outPolygons += node.polygons.length;
    for (const p of node.polygons) triangles += p.vertices.length - 2;
    if (node.front) stack.push([node.front, d + 1]);
    if (node.back) stack.push([node.back, d + 1]);
  }
  process.stdout.write(JSON.stringify({
    mesh,
    input_triangles: polygons.length,
    polygons: outPolygons,
    triangles,
    growth: triangles / polygons.length,
    nodes,
    depth,
    build_ms: buildMs,
  }) + '\n');
}

main();
