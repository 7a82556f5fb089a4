// Decoding of the data writeReport() embeds (docs/REPORT.md): base64 of gzip of JSON; voxel maps
// as diff-RLE frames, voxel sets as delta-encoded sorted indices.

export const UNKNOWN = 0, FREE = 1, OCCUPIED = 2, UNCHANGED = 3;

/** The embedded data as an object (async: the browser's own gzip decoder). */
export async function loadEmbeddedData(elementId = 'nbv-data') {
  const text = document.getElementById(elementId).textContent.trim();
  const bin = atob(text);
  const bytes = new Uint8Array(bin.length);
  for (let n = 0; n < bin.length; ++n) bytes[n] = bin.charCodeAt(n);
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('gzip'));
  const json = await new Response(stream).text();
  return JSON.parse(json);
}

/** Expands [value, count, ...] into a typed array of `count` entries. */
export function expandRle(rle, count, ArrayType = Uint8Array) {
  const out = new ArrayType(count);
  let at = 0;
  for (let p = 0; p < rle.length; p += 2) {
    const v = rle[p], n = rle[p + 1];
    if (v !== 0) out.fill(v, at, at + n);
    at += n;
  }
  if (at !== count) throw new Error(`RLE expands to ${at} entries, expected ${count}`);
  return out;
}

/** Applies a diff-RLE frame (UNCHANGED keeps `prev`) and returns the new map. */
export function applyDiffRle(prev, rle) {
  const out = prev.slice();
  let at = 0;
  for (let p = 0; p < rle.length; p += 2) {
    const v = rle[p], n = rle[p + 1];
    if (v !== UNCHANGED) out.fill(v, at, at + n);
    at += n;
  }
  if (at !== prev.length) throw new Error(`diff frame expands to ${at} entries, expected ${prev.length}`);
  return out;
}

/** Sorted voxel indices from first value + differences. */
export function deltaDecode(d) {
  const out = new Uint32Array(d.length);
  let acc = 0;
  for (let n = 0; n < d.length; ++n) { acc += d[n]; out[n] = acc; }
  return out;
}

/**
 * Lazily decoded maps: frame f is the map before iteration f (f = N: the final map). Frames left
 * out by the writer's size budget (null) show the nearest earlier kept frame.
 */
export class MapFrames {
  constructor(frames, count) {
    this.frames = frames;
    this.count = count;
    this.cache = new Map();
  }
  get length() { return this.frames.length; }
  /** The index of the frame actually shown for f. */
  keptIndex(f) {
    while (f > 0 && this.frames[f] === null) --f;
    return f;
  }
  get(f) {
    const k = this.keptIndex(f);
    if (this.cache.has(k)) return this.cache.get(k);
    let map;
    if (k === 0) {
      map = expandRle(this.frames[0], this.count);
    } else {
      map = applyDiffRle(this.get(k - 1), this.frames[k]);
    }
    this.cache.set(k, map);
    return map;
  }
}
