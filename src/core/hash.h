// SPDX-License-Identifier: BSD-3-Clause
// Integer hashing for the evaluation path: every random value of the noise is a hash of integer
// cell coordinates, a stream tag and the seed. Only 32-bit wrapping multiply, xor, add and shifts
// are used, so GLSL (uint) and OSL (signed int, arithmetic >>) reproduce it bit for bit; see
// docs/method.md, "Randomness".
#pragma once

#include <cstdint>

namespace lrp {

// The constants of the hashes below (docs/method.md, section 8); kernels that vectorise a hash
// use these, never retyped numbers.
constexpr uint32_t kHashMul1 = 0x7feb352dU, kHashMul2 = 0x846ca68bU;  // lowbias32's rounds
constexpr uint32_t kSeedSalt = 0x5bd1e995U;                           // mixed into the seed first
constexpr uint32_t kCellRowMul = 0x9e3779b9U;                         // the cell's row, 2^32 / golden ratio
constexpr uint32_t kCosineMul = 0x85ebca6bU;                          // a cosine's index in its local noise

// "lowbias32" integer finaliser (two multiply-xorshift rounds): a bijection of uint32 with good
// avalanche, cheap on every target.
inline uint32_t hash_u32(uint32_t x) {
    x ^= x >> 16;
    x *= kHashMul1;
    x ^= x >> 15;
    x *= kHashMul2;
    x ^= x >> 16;
    return x;
}

// Uniform float in [0, 1) from the top 24 bits: exact in float, identical on every target.
inline float hash_unit(uint32_t h) { return float(h >> 8) * (1.0f / 16777216.0f); }

// Key of one local noise: (seed, stream, cell). `stream` tells apart the strata and channels
// that share a cell grid. Coordinates are wrapped to 32 bits (two's complement).
// cell_key's first two rounds, which do not depend on the cell (for vectorised callers).
inline uint32_t cell_key_base(uint32_t seed, uint32_t stream) { return hash_u32(hash_u32(seed ^ kSeedSalt) + stream); }

// cell_key's last two rounds: `row` is cell_row_term(cy).
inline uint32_t cell_row_term(int32_t cy) { return uint32_t(cy) * kCellRowMul; }
inline uint32_t cell_key_from_base(uint32_t base, int32_t cx, uint32_t row) {
    return hash_u32(hash_u32(base ^ uint32_t(cx)) + row);
}

inline uint32_t cell_key(uint32_t seed, uint32_t stream, int32_t cx, int32_t cy) {
    return cell_key_from_base(cell_key_base(seed, stream), cx, cell_row_term(cy));
}

// Stream tags of the cell keys: distinct grids draw distinct randomness. Stratum s of channel c
// is stream 64 c + s (c < 16); the turbulence's two components use channels 16 and 17; the
// shift grid of random shifting two of its own: the cells' displacements and the rows' stagger.
constexpr uint32_t kStrataPerChannel = 64;
inline uint32_t stratum_stream(uint32_t channel, uint32_t stratum) { return channel * kStrataPerChannel + stratum; }
constexpr uint32_t kTurbulenceChannelX = 16, kTurbulenceChannelY = 17;
constexpr uint32_t kShiftStream = 0x40000000U, kStaggerStream = 0x40000001U;

// Uniform floats in [0, 1) from the high or the low 16 bits: two independent draws from one
// hash (lowbias32 mixes every input bit into both halves), exact in float on every target.
inline float hash_unit_high(uint32_t h) { return float(h >> 16) * (1.0f / 65536.0f); }
inline float hash_unit_low(uint32_t h) { return float(h & 0xffffU) * (1.0f / 65536.0f); }

// The random draws of cosine j of a local noise, from two hashes (the mirrors follow it): the
// table entry takes the top bits of the first (at most 10: table_size <= 1024) and the x jitter
// its low 16, the phase and the y jitter the two halves of the second. Two hashes per cosine
// instead of one per value: the per-pixel kernels spend most of their time in these multiplies.
struct CosineDraw {
    uint32_t table;  // chooses one of the sub-stratum's pre-sampled frequencies (top bits)
    float phase;     // cycles, [0, 1), 16 bits
    float jitter_x;  // [0, 1), 16 bits: position inside the frequency bin
    float jitter_y;
};

// The first hash of cosine j (the second is hash_u32 of it).
inline uint32_t cosine_hash(uint32_t key, uint32_t j) { return hash_u32(key + (j + 1U) * kCosineMul); }

inline CosineDraw cosine_draw(uint32_t key, uint32_t j) {
    CosineDraw d;
    const uint32_t h1 = cosine_hash(key, j), h2 = hash_u32(h1);
    d.table = h1;
    d.jitter_x = hash_unit_low(h1);
    d.phase = hash_unit_high(h2);
    d.jitter_y = hash_unit_low(h2);
    return d;
}

// ---- Digests (not the evaluation path): what a plan or a frame was made from

// FNV-1a over whole words, one word a step: a 64-bit digest of a sequence of numbers
// (mesh_digest, plan_fits). Start from kDigestBasis.
constexpr uint64_t kDigestBasis = 0xcbf29ce484222325ull;  // FNV-1a's offset basis
inline uint64_t digest_word(uint64_t digest, uint64_t word) { return (digest ^ word) * 0x100000001b3ull; }

}  // namespace lrp
