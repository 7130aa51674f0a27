// Unwraps a triangle mesh with xatlas (the wasm build of npm xatlas-web, default options) and
// writes an OBJ with the input's vertices and faces and per-corner vt, for `mercator metrics`.
// Usage: node run_xatlas.js IN.obj|IN.off OUT.obj   (prints {"seconds": ...} on stdout: the
// time of xatlas's Generate alone, file reading and writing excluded).
'use strict';
const fs = require('fs');
const path = require('path');
// The package is built for browsers only: pose as a web worker and hand it the wasm bytes.
globalThis.importScripts = () => {};
globalThis.self = {location: {href: __filename}};
const XAtlas = require('xatlas-web');
const wasmFile = require.resolve('xatlas-web/dist/xatlas-web.wasm');

function readMesh(file) {
  const text = fs.readFileSync(file, 'utf8');
  const positions = [];
  const indices = [];
  if (path.extname(file).toLowerCase() === '.off') {
    const tokens = text.replace(/#[^\n]*/g, '').split(/\s+/).filter((t) => t.length > 0);
    let i = tokens[0].toUpperCase() === 'OFF' ? 1 : 0;
    const nv = +tokens[i++], nf = +tokens[i++];
    i++;  // edges
    for (let v = 0; v < nv; ++v) positions.push(+tokens[i++], +tokens[i++], +tokens[i++]);
    for (let f = 0; f < nf; ++f) {
      const n = +tokens[i++];
      const c = [];
      for (let k = 0; k < n; ++k) c.push(+tokens[i++]);
      for (let k = 1; k + 1 < n; ++k) indices.push(c[0], c[k], c[k + 1]);
    }
  } else {
    for (const line of text.split('\n')) {
      const t = line.trim().split(/\s+/);
      if (t[0] === 'v') positions.push(+t[1], +t[2], +t[3]);
      if (t[0] === 'f') {
        const c = t.slice(1).map((s) => parseInt(s.split('/')[0], 10) - 1);
        for (let k = 1; k + 1 < c.length; ++k) indices.push(c[0], c[k], c[k + 1]);
      }
    }
  }
  return {positions, indices};
}

async function main() {
  const [input, output] = process.argv.slice(2);
  if (!input || !output) throw new Error('usage: node run_xatlas.js IN.obj|IN.off OUT.obj');
  const mesh = readMesh(input);
  const nv = mesh.positions.length / 3, ni = mesh.indices.length;
  if (nv > 65535) throw new Error(`${nv} vertices: xatlas-web 0.1.0 takes 16-bit indices (65535 at most)`);
  const xatlas = await XAtlas({TOTAL_MEMORY: 1 << 30, wasmBinary: fs.readFileSync(wasmFile)}).ready;
  xatlas.createAtlas();
  let info;
  try {
    info = xatlas.createMesh(nv, ni, false, false);
  } catch (e) {
    info = xatlas.createMesh(nv, ni);  // older bindings without the normals/uvs flags
  }
  xatlas.HEAPU16.set(mesh.indices, info.indexOffset / 2);  // 0.1.0 declares UInt16 indices
  xatlas.HEAPF32.set(mesh.positions, info.positionOffset / 4);
  const start = process.hrtime.bigint();
  xatlas.addMesh();
  xatlas.generateAtlas();
  const data = xatlas.getMeshData(info.meshId);
  const seconds = Number(process.hrtime.bigint() - start) / 1e9;
  const newIndex = new Uint32Array(xatlas.HEAPU32.buffer, data.indexOffset, data.newIndexCount);
  const xref = new Uint32Array(xatlas.HEAPU32.buffer, data.originalIndexOffset, data.newVertexCount);
  const uv = new Float32Array(xatlas.HEAPF32.buffer, data.uvOffset, data.newVertexCount * 2);
  // xatlas keeps the triangles in order: triangle t's corners are new vertices whose xref is the
  // input vertex; write the input's vertices and faces with one vt per new vertex.
  const out = ['# xatlas-web 0.1.0 (wasm), default options'];
  for (let v = 0; v < nv; ++v) {
    out.push(`v ${mesh.positions[3 * v]} ${mesh.positions[3 * v + 1]} ${mesh.positions[3 * v + 2]}`);
  }
  for (let v = 0; v < data.newVertexCount; ++v) out.push(`vt ${uv[2 * v]} ${uv[2 * v + 1]}`);
  let mismatched = 0;
  for (let t = 0; t < ni / 3; ++t) {
    const c = [];
    for (let k = 0; k < 3; ++k) {
      const n = newIndex[3 * t + k];
      if (xref[n] !== mesh.indices[3 * t + k]) ++mismatched;
      c.push(`${mesh.indices[3 * t + k] + 1}/${n + 1}`);
    }
    out.push(`f ${c.join(' ')}`);
  }
  fs.writeFileSync(output, out.join('\n') + '\n');
  xatlas.destroyAtlas();
  console.log(JSON.stringify({seconds, vertices: nv, faces: ni / 3, uv_vertices: data.newVertexCount,
                              mismatched_corners: mismatched}));
}

main().catch((e) => {
  console.error(`run_xatlas: error: ${e.message || e}`);
  process.exit(1);
});
