//! The project's one non-cryptographic hash: FNV-1a, 64 bit (the `fnv` crate), for names
//! that must be the same on every run, build, Rust version and platform: the directory the
//! embedded models are written to, and the deterministic Rerun recording id. (Plans and
//! goldens, which guard against tampering or drift, use SHA-256.)

use std::hash::Hasher;

/// FNV-1a 64 of the concatenation of `parts`.
pub fn stable_hash64<'a>(parts: impl IntoIterator<Item = &'a [u8]>) -> u64 {
    let mut h = fnv::FnvHasher::default();
    for p in parts {
        h.write(p);
    }
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::stable_hash64;

    #[test]
    fn is_fnv1a_64() {
        // The published FNV-1a 64 test vectors: "" and "a".
        assert_eq!(stable_hash64([&b""[..]]), 0xcbf2_9ce4_8422_2325);
        assert_eq!(stable_hash64([&b"a"[..]]), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(stable_hash64([&b"foo"[..]]), 0xdcb2_7518_fed9_d577);
        // Parts hash as their concatenation.
        assert_eq!(
            stable_hash64([&b"fo"[..], &b"o"[..]]),
            stable_hash64([&b"foo"[..]])
        );
    }
}
