//! aRNS core.
