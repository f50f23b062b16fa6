//! The crate's error type.

/// Everything that can go wrong when loading or simulating a MuJoCo model.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// `mj_loadXML` failed (missing file, malformed XML, unknown attribute, compile error, ...).
    #[error("MuJoCo could not load the model: {message}")]
    Load {
        /// MuJoCo's own error text, copied from its error buffer.
        message: String,
    },
    /// MuJoCo called `mju_error` (e.g. "Stack overflow"). The [`crate::Data`] involved is
    /// poisoned until [`crate::Data::reset`].
    #[error("MuJoCo fatal error: {message}")]
    Fatal {
        /// The message MuJoCo passed to `mju_error`.
        message: String,
    },
    /// An earlier call on this [`crate::Data`] hit a [`Error::Fatal`]; its internal state
    /// (e.g. the stack pointer) is inconsistent until [`crate::Data::reset`].
    #[error("mjData is poisoned by an earlier MuJoCo fatal error; call Data::reset()")]
    Poisoned,
    /// The loaded `libmujoco` reports a different version than the headers the bindings
    /// were generated from.
    #[error("libmujoco version {library} differs from header version {header}")]
    VersionMismatch {
        /// `mj_version()` of the library found at run time.
        library: i32,
        /// `mjVERSION_HEADER` at build time.
        header: i32,
    },
    /// A path or XML string that cannot be passed to C (interior NUL byte, too large, empty).
    #[error("invalid input: {reason}")]
    InvalidInput {
        /// What is wrong with it.
        reason: String,
    },
    /// A keyframe index beyond the model's `nkey`.
    #[error("keyframe {index} out of range (model has {nkey})")]
    KeyframeOutOfRange {
        /// The requested keyframe.
        index: usize,
        /// How many keyframes the model has.
        nkey: usize,
    },
    /// Two [`crate::Data`] that must share one [`crate::Model`] (the same `Arc`) do not.
    #[error("the two Data belong to different Models")]
    ModelMismatch,
    /// An output buffer of the wrong length.
    #[error("buffer has length {got}, expected {expected}")]
    BufferLength {
        /// Required number of elements.
        expected: usize,
        /// Number of elements passed.
        got: usize,
    },
}
