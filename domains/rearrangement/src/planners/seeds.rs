//! The seeds of the planners' random streams: the one function the MS-MCTS family and the repair
//! of `ms-mcts-fvs` derive their searches' seeds with (a leaf module, so that they need not import
//! each other).

/// A seed for search `b` of `a` derived from `seed` (SplitMix64 mixing), so that every stage
/// and retry draws an independent, reproducible stream.
pub fn derive_seed(seed: u64, a: u64, b: u64) -> u64 {
    fn mix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    mix(mix(mix(seed) ^ a) ^ b.rotate_left(32))
}
