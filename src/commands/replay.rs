//! `arns replay` (being implemented).

use super::Failure;

/// Arguments of `arns replay`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Entry point.
pub fn main(_args: Args) -> Result<u8, Failure> {
    Err(super::runtime(anyhow::anyhow!("`arns replay` is not implemented yet")))
}
