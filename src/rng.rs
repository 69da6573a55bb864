//! The one random stream of the crate: thermal draws, Langevin kicks, camera noise and
//! the fits' synthetic checks all draw from it, so that a seed means the same numbers
//! on every platform and at every thread count.

use rand::SeedableRng;

/// The random stream with seed `seed` (xoshiro256++, stable
/// across platforms and thread counts).
pub fn rng(seed: u64) -> rand::rngs::Xoshiro256PlusPlus {
    rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed)
}
