// reduce.wgsl: the statistics of a chunk's records where they lie, twin of src/stats/reduce.rs
// (the sums and extremes of each statistics column) and of the flag counts of src/run/scan.rs.
// `tiles_main` reduces each tile of TILE samples in a workgroup of LANES lanes; `blocks_main`
// combines the tiles of each block. Both write, per tile or block, the count of each predicate
// then COLUMN_WORDS words per column (`ColumnSums::to_words`). The chunk starts at a block.

struct Params {
    zero: u32,
    // Samples in the chunk, words per record (the last holds the flags), statistics columns,
    // predicates, and the flag bits that make a sample invalid (excluded from the columns).
    n: u32,
    words: u32,
    columns: u32,
    predicates: u32,
    invalid: u32,
    // Tiles in the chunk, and the index in block_out of its first block (the chunk's slot in
    // its submission).
    tiles: u32,
    block_base: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> records: array<u32>;
// A descriptor of each column (8 words: kind, four record words, a constant's bits; kind 0 is
// record word w0, the others margins, twins of MarginWords::at), then (all, none) per
// predicate: a flag word f counts when (f & all) == all and (f & none) == 0.
@group(0) @binding(2) var<storage, read> plan: array<u32>;
@group(0) @binding(3) var<storage, read_write> tile_out: array<u32>;
@group(0) @binding(4) var<storage, read_write> block_out: array<u32>;

const LANES: u32 = 256u;
const ROWS: u32 = 8u;
const TILE: u32 = 2048u;
const BLOCK_TILES: u32 = 32u;
const COLUMN_WORDS: u32 = 10u;
const MAX_PREDICATES: u32 = 64u;
const NONE: u32 = 0xFFFFFFFFu;

var<workgroup> a1: array<f32, 256>;
var<workgroup> a2: array<f32, 256>;
var<workgroup> counts: array<atomic<u32>, 64>;
var<workgroup> w_n: atomic<u32>;
var<workgroup> w_nan: atomic<u32>;
var<workgroup> w_inf: atomic<u32>;
var<workgroup> w_first: atomic<u32>;
var<workgroup> w_kmin: atomic<u32>;
var<workgroup> w_kmax: atomic<u32>;
var<workgroup> w_pmin: atomic<u32>;
var<workgroup> w_pmax: atomic<u32>;

fn flush(x: f32) -> f32 {
    return select(x, 0.0, (bitcast<u32>(x) & 0x7F800000u) == 0u);
}

fn order_key(b: u32) -> u32 {
    return select(b | 0x80000000u, ~b, (b & 0x80000000u) != 0u);
}

fn special(b: u32) -> bool {
    return (b & 0x7F800000u) == 0x7F800000u;
}

// The bits of column `col` of record `rec` (an index into the chunk).
fn column_value(col: u32, rec: u32) -> u32 {
    let d = col * 8u;
    let at = rec * P.words;
    let kind = plan[d];
    if kind == 0u {
        return records[at + plan[d + 1u]];
    }
    let v0 = flush(bitcast<f32>(records[at + plan[d + 1u]]));
    let c = bitcast<f32>(plan[d + 5u]);
    if kind == KIND_BELOW {
        return bitcast<u32>(flush(c - v0));
    }
    if kind == KIND_RATE {
        // On the bits: zero (after the flush), past the cutoff (infinities included), NaN.
        let a = bitcast<u32>(v0) & 0x7FFFFFFFu;
        let zero = a == 0u;
        let nan = a > 0x7F800000u;
        let big = a >= RATE_CUTOFF_BITS && !nan;
        var r = div(1.0, select(v0, 1.0, zero || big || nan));
        r = select(r, f32_inf(), zero);
        r = select(r, 0.0, big);
        r = select(r, f32_nan(), nan);
        return bitcast<u32>(flush(r - c));
    }
    let v1 = flush(bitcast<f32>(records[at + plan[d + 2u]]));
    let v2 = flush(bitcast<f32>(records[at + plan[d + 3u]]));
    let v3 = flush(bitcast<f32>(records[at + plan[d + 4u]]));
    return bitcast<u32>(flush(mul(flush(mad(v0, v1, v2)), v3)));
}

fn out_words() -> u32 {
    return P.predicates + P.columns * COLUMN_WORDS;
}

fn reset_column() {
    atomicStore(&w_n, 0u);
    atomicStore(&w_nan, 0u);
    atomicStore(&w_inf, 0u);
    atomicStore(&w_first, NONE);
    atomicStore(&w_kmin, NONE);
    atomicStore(&w_kmax, 0u);
    atomicStore(&w_pmin, NONE);
    atomicStore(&w_pmax, NONE);
}

// Halving tree over the first `size` entries of a1 and a2 (every lane calls it).
fn halve(l: u32, size: u32) {
    for (var h = size / 2u; h > 0u; h = h / 2u) {
        if l < h {
            a1[l] = flush(a1[l] + a1[l + h]);
            a2[l] = flush(a2[l] + a2[l + h]);
        }
        workgroupBarrier();
    }
}

// The words of the column just reduced, with shift `c` (`ColumnSums::to_words`).
fn column_words(c: f32) -> array<u32, 10> {
    return array<u32, 10>(
        atomicLoad(&w_n), atomicLoad(&w_nan), atomicLoad(&w_inf),
        bitcast<u32>(c), bitcast<u32>(a1[0]), bitcast<u32>(a2[0]),
        atomicLoad(&w_kmin), atomicLoad(&w_pmin), atomicLoad(&w_kmax), atomicLoad(&w_pmax),
    );
}

@compute @workgroup_size(256)
fn tiles_main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) l: u32) {
    let t = wg.x;
    let base = t * TILE;
    let m = min(TILE, P.n - base);
    // Position of this tile's first sample in its block.
    let offset = (t % BLOCK_TILES) * TILE;
    var flags: array<u32, 8>;
    var live = 0u;
    for (var r = 0u; r < ROWS; r++) {
        let p = l + r * LANES;
        if p < m {
            flags[r] = records[(base + p) * P.words + P.words - 1u];
            live |= 1u << r;
        }
    }
    if l < MAX_PREDICATES {
        atomicStore(&counts[l], 0u);
    }
    workgroupBarrier();
    for (var k = 0u; k < P.predicates; k++) {
        let all = plan[8u * P.columns + 2u * k];
        let none = plan[8u * P.columns + 2u * k + 1u];
        var c = 0u;
        for (var r = 0u; r < ROWS; r++) {
            let f = flags[r];
            if (live & (1u << r)) != 0u && (f & all) == all && (f & none) == 0u {
                c += 1u;
            }
        }
        if c > 0u {
            atomicAdd(&counts[k], c);
        }
    }
    workgroupBarrier();
    let out = t * out_words();
    if l < P.predicates {
        tile_out[out + l] = atomicLoad(&counts[l]);
    }
    for (var col = 0u; col < P.columns; col++) {
        if l == 0u {
            reset_column();
        }
        workgroupBarrier();
        var x: array<u32, 8>;
        var ok = 0u;
        var n = 0u;
        var nan = 0u;
        var inf = 0u;
        var first = NONE;
        var kmin = NONE;
        var kmax = 0u;
        for (var r = 0u; r < ROWS; r++) {
            let p = l + r * LANES;
            if (live & (1u << r)) != 0u && (flags[r] & P.invalid) == 0u {
                let b = column_value(col, base + p);
                x[r] = b;
                if special(b) {
                    if (b & 0x007FFFFFu) != 0u {
                        nan += 1u;
                    } else {
                        inf += 1u;
                    }
                } else {
                    ok |= 1u << r;
                    n += 1u;
                    first = min(first, p);
                    kmin = min(kmin, order_key(b));
                    kmax = max(kmax, order_key(b));
                }
            }
        }
        // Only the atomics that can change a value (a plain load first: on a software driver
        // an atomic is a locked instruction, and most lanes change nothing).
        if n > 0u {
            atomicAdd(&w_n, n);
        }
        if nan > 0u {
            atomicAdd(&w_nan, nan);
        }
        if inf > 0u {
            atomicAdd(&w_inf, inf);
        }
        if first < atomicLoad(&w_first) {
            atomicMin(&w_first, first);
        }
        if kmin < atomicLoad(&w_kmin) {
            atomicMin(&w_kmin, kmin);
        }
        if kmax > atomicLoad(&w_kmax) {
            atomicMax(&w_kmax, kmax);
        }
        workgroupBarrier();
        let lo = atomicLoad(&w_kmin);
        let hi = atomicLoad(&w_kmax);
        let at = atomicLoad(&w_first);
        for (var r = 0u; r < ROWS; r++) {
            let p = l + r * LANES;
            if (ok & (1u << r)) != 0u {
                if order_key(x[r]) == lo && offset + p < atomicLoad(&w_pmin) {
                    atomicMin(&w_pmin, offset + p);
                }
                if order_key(x[r]) == hi && offset + p < atomicLoad(&w_pmax) {
                    atomicMin(&w_pmax, offset + p);
                }
            }
        }
        let c = select(0.0, flush(bitcast<f32>(column_value(col, base + select(0u, at, at != NONE)))), at != NONE);
        var s1 = 0.0;
        var s2 = 0.0;
        for (var r = 0u; r < ROWS; r++) {
            let d = select(0.0, flush(flush(bitcast<f32>(x[r])) - c), (ok & (1u << r)) != 0u);
            s1 = flush(s1 + d);
            s2 = flush(s2 + flush(mul(d, d)));
        }
        a1[l] = s1;
        a2[l] = s2;
        workgroupBarrier();
        halve(l, LANES);
        if l == 0u {
            var v = column_words(c);
            for (var j = 0u; j < COLUMN_WORDS; j++) {
                tile_out[out + P.predicates + col * COLUMN_WORDS + j] = v[j];
            }
        }
        workgroupBarrier();
    }
}

@compute @workgroup_size(32)
fn blocks_main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) i: u32) {
    let b = wg.x;
    let t = b * BLOCK_TILES + i;
    let present = t < P.tiles;
    let words = out_words();
    let last = min(P.tiles, (b + 1u) * BLOCK_TILES);
    let out = (P.block_base + b) * words;
    for (var k = i; k < P.predicates; k += BLOCK_TILES) {
        var c = 0u;
        for (var u = b * BLOCK_TILES; u < last; u++) {
            c += tile_out[u * words + k];
        }
        block_out[out + k] = c;
    }
    for (var col = 0u; col < P.columns; col++) {
        if i == 0u {
            reset_column();
        }
        workgroupBarrier();
        let at = t * words + P.predicates + col * COLUMN_WORDS;
        var n = 0u;
        if present {
            n = tile_out[at];
            atomicAdd(&w_n, n);
            atomicAdd(&w_nan, tile_out[at + 1u]);
            atomicAdd(&w_inf, tile_out[at + 2u]);
            if n > 0u {
                atomicMin(&w_first, i);
                atomicMin(&w_kmin, tile_out[at + 6u]);
                atomicMax(&w_kmax, tile_out[at + 8u]);
            }
        }
        workgroupBarrier();
        let lead = atomicLoad(&w_first);
        let lo = atomicLoad(&w_kmin);
        let hi = atomicLoad(&w_kmax);
        let lead_at = (b * BLOCK_TILES + select(0u, lead, lead != NONE)) * words + P.predicates + col * COLUMN_WORDS;
        let c = select(0.0, bitcast<f32>(tile_out[lead_at + 3u]), lead != NONE);
        var s1 = 0.0;
        var s2 = 0.0;
        if present && n > 0u {
            if tile_out[at + 6u] == lo {
                atomicMin(&w_pmin, tile_out[at + 7u]);
            }
            if tile_out[at + 8u] == hi {
                atomicMin(&w_pmax, tile_out[at + 9u]);
            }
            let ts1 = bitcast<f32>(tile_out[at + 4u]);
            let ts2 = bitcast<f32>(tile_out[at + 5u]);
            let d = flush(bitcast<f32>(tile_out[at + 3u]) - c);
            let nd = flush(mul(f32(n), d));
            s1 = flush(ts1 + nd);
            s2 = flush(ts2 + flush(mul(d, flush(flush(ts1 + ts1) + nd))));
        }
        a1[i] = s1;
        a2[i] = s2;
        workgroupBarrier();
        halve(i, BLOCK_TILES);
        if i == 0u {
            var v = column_words(c);
            for (var j = 0u; j < COLUMN_WORDS; j++) {
                block_out[out + P.predicates + col * COLUMN_WORDS + j] = v[j];
            }
        }
        workgroupBarrier();
    }
}
