//! How the core's serde structs write the values that serde has no fitting form for, used
//! as `#[serde(with = "crate::serde_repr::...")]`: [`float`], an `f64` that may be
//! non-finite (a snapshot must carry an info value that overflowed, exactly); [`mat`], a
//! 3×3 matrix as the rows a person writes and numpy reads.

pub mod float;
pub mod mat;
