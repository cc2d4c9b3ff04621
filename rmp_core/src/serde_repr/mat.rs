//! Serde representation of 3×3 matrices as row-major nested arrays
//! (`[[r00, r01, r02], [r10, ...], ...]`), the layout a person writes and numpy reads.

use nalgebra::{Matrix3, Scalar};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Serialise a matrix as three rows.
pub fn serialize<S: Serializer, T: Scalar + Serialize>(m: &Matrix3<T>, s: S) -> Result<S::Ok, S::Error> {
    let rows: [[T; 3]; 3] = std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)].clone()));
    rows.serialize(s)
}

/// Deserialise a matrix from three rows.
pub fn deserialize<'de, D: Deserializer<'de>, T: Scalar + Deserialize<'de>>(
    d: D,
) -> Result<Matrix3<T>, D::Error> {
    let rows = <[[T; 3]; 3]>::deserialize(d)?;
    Ok(Matrix3::from_fn(|i, j| rows[i][j].clone()))
}
