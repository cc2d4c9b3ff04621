//! A learned policy's actor: a multilayer perceptron evaluated in `f64` in one fixed order.
//!
//! A policy trained with torch acts in `f32` through kernels (MKL, oneDNN) that choose
//! their blocking and threads at run time, so the same observation can give actions that
//! differ in their last bits between runs, and a chaotic closed loop then ends elsewhere.
//! [`Mlp::forward`] sums each unit as `b + w₀x₀ + w₁x₁ + …` in the order of its inputs,
//! one row at a time, without fused multiply-adds (Rust never contracts `a * b + c`):
//! the result depends on the weights and the observation only, not on the batch's size,
//! its split between threads or the SIMD width. The activations are the `std` functions
//! (`tanh`, `exp`, `ln_1p`, `exp_m1`), which are the platform's libm: the same on every
//! call of one build on one machine.

use crate::error::{Result, RmpError};

/// An activation applied elementwise after a layer (torch's modules of the same names;
/// `LeakyReLU` with slope 0.01, `Softplus` with β = 1 and threshold 20, as their
/// defaults).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Activation {
    /// None: the affine map alone.
    Identity,
    /// `tanh x`.
    Tanh,
    /// `max(x, 0)`.
    Relu,
    /// `x` for `x > 0`, `eˣ − 1` else.
    Elu,
    /// `x` for `x ≥ 0`, `0.01 x` else.
    LeakyRelu,
    /// `x / (1 + e⁻ˣ)`.
    Silu,
    /// `ln(1 + eˣ)`, and `x` itself beyond 20.
    Softplus,
}

impl Activation {
    /// The activation of torch module `name` (`"Tanh"`, `"ReLU"`, …; `None`: identity).
    pub fn from_name(name: Option<&str>) -> Result<Self> {
        Ok(match name {
            None | Some("Identity") => Self::Identity,
            Some("Tanh") => Self::Tanh,
            Some("ReLU") => Self::Relu,
            Some("ELU") => Self::Elu,
            Some("LeakyReLU") => Self::LeakyRelu,
            Some("SiLU") => Self::Silu,
            Some("Softplus") => Self::Softplus,
            Some(other) => {
                return Err(RmpError::Invalid {
                    field: "activation".into(),
                    why: format!("{other:?} is not one of Tanh, ReLU, ELU, LeakyReLU, SiLU, Softplus"),
                });
            }
        })
    }

    fn apply(self, x: f64) -> f64 {
        match self {
            Self::Identity => x,
            Self::Tanh => x.tanh(),
            Self::Relu => x.max(0.0),
            Self::Elu => {
                if x > 0.0 {
                    x
                } else {
                    x.exp_m1()
                }
            }
            Self::LeakyRelu => {
                if x >= 0.0 {
                    x
                } else {
                    0.01 * x
                }
            }
            Self::Silu => x / (1.0 + (-x).exp()),
            Self::Softplus => {
                if x > 20.0 {
                    x
                } else {
                    x.exp().ln_1p()
                }
            }
        }
    }
}

/// One layer: `y = activation(W x + b)`, `W` of `outputs × inputs`, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Dense {
    weight: Vec<f64>,
    bias: Vec<f64>,
    inputs: usize,
    activation: Activation,
}

impl Dense {
    /// A layer of `bias.len()` units over `inputs` inputs; `weight` is row-major,
    /// `bias.len() × inputs`. Every entry must be finite.
    pub fn new(weight: Vec<f64>, bias: Vec<f64>, inputs: usize, activation: Activation) -> Result<Self> {
        if inputs == 0 || bias.is_empty() || weight.len() != bias.len() * inputs {
            return Err(RmpError::Invalid {
                field: "weight".into(),
                why: format!(
                    "{} entries for {} units over {inputs} inputs (expected units × inputs > 0)",
                    weight.len(),
                    bias.len()
                ),
            });
        }
        if !weight.iter().chain(&bias).all(|v| v.is_finite()) {
            return Err(RmpError::NonFinite { field: "weight".into() });
        }
        Ok(Self { weight, bias, inputs, activation })
    }

    /// Number of units (outputs).
    pub fn outputs(&self) -> usize {
        self.bias.len()
    }

    fn forward(&self, x: &[f64], y: &mut [f64]) {
        // Each unit's sum is `b + w_0 x_0 + w_1 x_1 + ...` in that order. Four units at a
        // time keep four independent sums in flight (one sum alone waits on its last
        // addition at every term); each is still summed in its own order, so the bits are
        // those of one unit at a time.
        const U: usize = 4;
        let n = self.inputs;
        let mut ys = y.chunks_exact_mut(U);
        let mut ws = self.weight.chunks_exact(U * n);
        let mut bs = self.bias.chunks_exact(U);
        for ((yq, wq), bq) in (&mut ys).zip(&mut ws).zip(&mut bs) {
            let mut acc: [f64; U] = bq.try_into().expect("U biases");
            for (k, xk) in x.iter().enumerate() {
                for (u, a) in acc.iter_mut().enumerate() {
                    *a += wq[u * n + k] * xk;
                }
            }
            for (yj, a) in yq.iter_mut().zip(acc) {
                *yj = self.activation.apply(a);
            }
        }
        let rest = ys.into_remainder().iter_mut().zip(ws.remainder().chunks_exact(n));
        for ((yj, row), b) in rest.zip(bs.remainder()) {
            let mut acc = *b;
            for (w, xk) in row.iter().zip(x) {
                acc += w * xk;
            }
            *yj = self.activation.apply(acc);
        }
    }
}

/// A chain of [`Dense`] layers, then `tanh` on the output if `squash` (SAC's and TD3's
/// actors act in `[−1, 1]` through it).
///
/// # Example
/// ```
/// use rmp_core::control::mlp::{Activation, Dense, Mlp};
/// // y = tanh(2 x₀ − x₁ + 0.5)
/// let layer = Dense::new(vec![2.0, -1.0], vec![0.5], 2, Activation::Tanh).unwrap();
/// let mlp = Mlp::new(vec![layer], false).unwrap();
/// let mut y = [0.0];
/// mlp.forward(&[1.0, 3.0], &mut y);
/// assert_eq!(y[0], (-0.5f64).tanh());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    layers: Vec<Dense>,
    squash: bool,
    width: usize,
}

impl Mlp {
    /// The chain `layers` (each layer's inputs the previous one's units).
    pub fn new(layers: Vec<Dense>, squash: bool) -> Result<Self> {
        if layers.is_empty() {
            return Err(RmpError::Invalid { field: "layers".into(), why: "no layer".into() });
        }
        for (i, pair) in layers.windows(2).enumerate() {
            if pair[1].inputs != pair[0].outputs() {
                return Err(RmpError::Invalid {
                    field: format!("layers[{}]", i + 1),
                    why: format!("{} inputs after a layer of {} units", pair[1].inputs, pair[0].outputs()),
                });
            }
        }
        let width = layers.iter().map(|l| l.outputs().max(l.inputs)).max().unwrap_or(0);
        Ok(Self { layers, squash, width })
    }

    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.layers[0].inputs
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.layers[self.layers.len() - 1].outputs()
    }

    /// The output for one input `x` (`inputs()` long) into `y` (`outputs()` long).
    pub fn forward(&self, x: &[f64], y: &mut [f64]) {
        let mut scratch = vec![0.0; 2 * self.width];
        self.forward_with(x, y, &mut scratch);
    }

    /// [`Mlp::forward`] with a scratch buffer of `2 × width` for the layers' outputs.
    fn forward_with(&self, x: &[f64], y: &mut [f64], scratch: &mut [f64]) {
        assert!(x.len() == self.inputs() && y.len() == self.outputs(), "Mlp::forward: lengths");
        let (mut a, mut b) = scratch.split_at_mut(self.width);
        a[..x.len()].copy_from_slice(x);
        let mut n = x.len();
        for layer in &self.layers {
            let m = layer.outputs();
            layer.forward(&a[..n], &mut b[..m]);
            std::mem::swap(&mut a, &mut b);
            n = m;
        }
        for (yj, v) in y.iter_mut().zip(&a[..n]) {
            *yj = if self.squash { v.tanh() } else { *v };
        }
    }

    /// Actions for a batch of `f32` observations (`N × inputs()`, row-major) into `out`
    /// (`N × outputs()`): each row's output rounded once to `f32` and clipped to
    /// `[−1, 1]`, as SB3's `predict` clips into the action box.
    pub fn actions(&self, obs: &[f32], out: &mut [f32]) {
        let (ni, no) = (self.inputs(), self.outputs());
        assert!(obs.len().is_multiple_of(ni) && out.len() == obs.len() / ni * no, "Mlp::actions: lengths");
        let mut x = vec![0.0; ni];
        let mut y = vec![0.0; no];
        let mut scratch = vec![0.0; 2 * self.width];
        for (o, a) in obs.chunks_exact(ni).zip(out.chunks_exact_mut(no)) {
            for (xk, ok) in x.iter_mut().zip(o) {
                *xk = f64::from(*ok);
            }
            self.forward_with(&x, &mut y, &mut scratch);
            for (ak, yk) in a.iter_mut().zip(&y) {
                *ak = (*yk as f32).clamp(-1.0, 1.0);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn net() -> Mlp {
        let l1 = Dense::new(vec![0.3, -0.2, 0.1, 0.7, 0.05, -0.4], vec![0.01, -0.02], 3, Activation::Tanh)
            .unwrap();
        let l2 = Dense::new(vec![1.5, -2.0], vec![0.1], 2, Activation::Identity).unwrap();
        Mlp::new(vec![l1, l2], false).unwrap()
    }

    #[test]
    fn forward_is_the_affine_maps_and_activations_in_order() {
        let x: [f64; 3] = [0.5, -1.0, 2.0];
        let h0 = (0.01 + 0.3 * x[0] + -0.2 * x[1] + 0.1 * x[2]).tanh();
        let h1 = (-0.02 + 0.7 * x[0] + 0.05 * x[1] + -0.4 * x[2]).tanh();
        let mut y = [0.0];
        net().forward(&x, &mut y);
        assert_eq!(y[0], 0.1 + 1.5 * h0 + -2.0 * h1);
    }

    #[test]
    fn a_row_acts_the_same_alone_or_in_any_batch() {
        let mlp = net();
        let obs: Vec<f32> = (0..30).map(|i| (i as f32 * 0.37).sin()).collect();
        let mut all = vec![0.0; 10];
        mlp.actions(&obs, &mut all);
        for (row, want) in obs.chunks_exact(3).zip(&all) {
            let mut one = [0.0];
            mlp.actions(row, &mut one);
            assert_eq!(one[0].to_bits(), want.to_bits());
        }
    }

    #[test]
    fn units_in_fours_sum_as_one_unit_at_a_time() {
        // 9 units (two groups of four and one left over) over 33 inputs, weights of every
        // magnitude: each output is the sequential sum b + w_0 x_0 + ..., bit for bit.
        let (units, inputs) = (9, 33);
        let v = |i: usize| ((i * 7919 % 1000) as f64 - 500.0) * 10f64.powi((i % 13) as i32 - 6);
        let weight: Vec<f64> = (0..units * inputs).map(v).collect();
        let bias: Vec<f64> = (0..units).map(|j| v(j + 5000)).collect();
        let x: Vec<f64> = (0..inputs).map(|k| v(k + 9000)).collect();
        let layer = Dense::new(weight.clone(), bias.clone(), inputs, Activation::Identity).unwrap();
        let mut y = vec![0.0; units];
        layer.forward(&x, &mut y);
        for j in 0..units {
            let mut want = bias[j];
            for k in 0..inputs {
                want += weight[j * inputs + k] * x[k];
            }
            assert_eq!(y[j].to_bits(), want.to_bits(), "unit {j}");
        }
    }

    #[test]
    fn actions_are_clipped_to_the_box() {
        let big = Dense::new(vec![100.0], vec![0.0], 1, Activation::Identity).unwrap();
        let mlp = Mlp::new(vec![big], false).unwrap();
        let mut out = [0.0; 2];
        mlp.actions(&[1.0, -1.0], &mut out);
        assert_eq!(out, [1.0, -1.0]);
    }

    #[test]
    fn mismatched_shapes_and_non_finite_weights_are_refused() {
        assert!(Dense::new(vec![1.0; 5], vec![0.0; 2], 3, Activation::Relu).is_err());
        assert!(Dense::new(vec![f64::NAN], vec![0.0], 1, Activation::Relu).is_err());
        let a = Dense::new(vec![1.0; 6], vec![0.0; 2], 3, Activation::Relu).unwrap();
        let b = Dense::new(vec![1.0; 3], vec![0.0], 3, Activation::Relu).unwrap();
        assert!(Mlp::new(vec![a, b], false).is_err());
        assert!(Activation::from_name(Some("GELU")).is_err());
    }
}
