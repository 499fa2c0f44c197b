//! Randomization kinds as values (DESIGN principle 2). Generators state which kinds they
//! support; the kind is parsed once and then passed as a value into one generic routine.

use crate::error::{Error, Result};

/// How a low-discrepancy construction is randomized.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Scramble {
    /// The deterministic construction.
    None,
    /// Random digital shift: every coordinate's bits xor-ed with one random word per
    /// dimension (base 2). Keeps the (t,m,s)-net properties.
    Shift,
    /// Linear matrix scramble (Matoušek 1998) + digital shift: each generator matrix is
    /// multiplied by a random non-singular lower-triangular matrix. What scipy calls `scramble`.
    Lms,
    /// Random digit permutations: one random permutation of the b digits per digit position
    /// and dimension (Faure & Tezuka; pbrt-v4 §8.6.2).
    Permute,
    /// Nested uniform (Owen 1995) scrambling by a hash: each digit is permuted by a function of
    /// the digits above it. Base 2 uses a Laine–Karras-style hash (Burley 2020).
    Owen,
    /// Owen scrambling with every bit flipped by an independent hash of all higher bits:
    /// exact nested uniform scrambling, at one hash per bit.
    OwenExact,
}

impl Scramble {
    /// Every kind, in listing order.
    pub const ALL: [Scramble; 6] = [
        Scramble::None,
        Scramble::Shift,
        Scramble::Lms,
        Scramble::Permute,
        Scramble::Owen,
        Scramble::OwenExact,
    ];

    /// The kind's name as used by the CLI and Python.
    pub fn name(self) -> &'static str {
        match self {
            Scramble::None => "none",
            Scramble::Shift => "shift",
            Scramble::Lms => "lms",
            Scramble::Permute => "permute",
            Scramble::Owen => "owen",
            Scramble::OwenExact => "owen-exact",
        }
    }

    /// Parses a name, accepting only the kinds in `allowed`; `pattern` names the owner for
    /// the message.
    pub fn parse(name: &str, pattern: &str, allowed: &[Scramble]) -> Result<Scramble> {
        let names: Vec<&str> = allowed.iter().map(|s| s.name()).collect();
        let norm = name.trim().to_ascii_lowercase().replace('_', "-");
        allowed
            .iter()
            .copied()
            .find(|s| s.name() == norm)
            .ok_or_else(|| Error::unknown(&format!("scramble kind for {pattern}"), name, &names))
    }
}
