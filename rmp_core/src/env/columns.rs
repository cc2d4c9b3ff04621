//! The outputs of a batch as columns, one array per quantity, which is how vector-env
//! front ends hand them out (Gymnasium's arrays, SB3's buffers). A batch step can write
//! them while each env's record is still in cache, on the threads that stepped it
//! ([`crate::env::BatchEnv::step_columns`]).

use crate::env::observation::OBS_DIM;
use crate::env::output::{EnvOutput, INFO_KEYS, StepInfo, info_keys};
use crate::env::reward::RewardTerms;
use crate::error::{Result, try_vec};

/// A column of [`InfoColumns`] by its type (for front ends that walk the keys).
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// `f64` values.
    F64(Vec<f64>),
    /// Flags.
    Bool(Vec<bool>),
    /// Codes.
    U8(Vec<u8>),
}

impl From<Vec<f64>> for Column {
    fn from(v: Vec<f64>) -> Self {
        Column::F64(v)
    }
}

impl From<Vec<bool>> for Column {
    fn from(v: Vec<bool>) -> Self {
        Column::Bool(v)
    }
}

impl From<Vec<u8>> for Column {
    fn from(v: Vec<u8>) -> Self {
        Column::U8(v)
    }
}

/// The info columns, their views and writers, from the one list of keys
/// ([`crate::env::output`]'s `info_keys!`).
macro_rules! info_columns {
    ($( $(#[doc = $doc:literal])* $key:ident : $ty:ty => $col:ty $(, serde($($serde:tt)*))? ; )*) => {
        /// The info of every env, one column per key of [`INFO_KEYS`], then the reward's
        /// terms.
        #[derive(Debug, Clone, PartialEq, Default)]
        pub struct InfoColumns {
            $( $(#[doc = $doc])* pub $key: Vec<$col>, )*
            /// The reward's terms, one column per term in the order of [`RewardTerms::NAMES`].
            pub reward_terms: [Vec<f64>; RewardTerms::COUNT],
        }

        impl InfoColumns {
            fn zeroed(n: usize) -> Result<Self> {
                let mut c = Self::default();
                $( c.$key = try_vec("num_envs", n, <$col>::default())?; )*
                for t in &mut c.reward_terms {
                    *t = try_vec("num_envs", n, 0.0)?;
                }
                Ok(c)
            }

            fn as_mut(&mut self) -> InfoMut<'_> {
                InfoMut {
                    $( $key: &mut self.$key, )*
                    reward_terms: self.reward_terms.each_mut().map(Vec::as_mut_slice),
                }
            }

            /// The columns by key, in the order of [`INFO_KEYS`], and the reward's terms in
            /// the order of [`RewardTerms::NAMES`].
            ///
            /// # Example
            /// ```
            /// use rmp_core::env::{AutoresetMode, BatchEnv, Column, EnvConfig, INFO_KEYS, OutputColumns};
            /// let env = BatchEnv::new(EnvConfig::default(), 2, 0, AutoresetMode::NextStep, 1).unwrap();
            /// let c = OutputColumns::gather(env.outputs(), false).unwrap();
            /// let (columns, _terms) = c.info.into_columns();
            /// assert_eq!(columns.each_ref().map(|(k, _)| *k), INFO_KEYS);
            /// assert!(matches!(&columns[0].1, Column::F64(v) if v.len() == 2));
            /// ```
            pub fn into_columns(
                self,
            ) -> ([(&'static str, Column); INFO_KEYS.len()], [Vec<f64>; RewardTerms::COUNT]) {
                ([$( (stringify!($key), Column::from(self.$key)), )*], self.reward_terms)
            }
        }

        #[derive(Default)]
        pub(crate) struct InfoMut<'a> {
            $( $key: &'a mut [$col], )*
            reward_terms: [&'a mut [f64]; RewardTerms::COUNT],
        }

        impl InfoMut<'_> {
            fn split_at(mut self, k: usize) -> (Self, Self) {
                let mut tail = Self::default();
                $( (self.$key, tail.$key) = std::mem::take(&mut self.$key).split_at_mut(k); )*
                for (head, tail) in self.reward_terms.iter_mut().zip(&mut tail.reward_terms) {
                    (*head, *tail) = std::mem::take(head).split_at_mut(k);
                }
                (self, tail)
            }

            #[inline]
            fn set(&mut self, i: usize, info: &StepInfo) {
                $( self.$key[i] = info.$key.into(); )*
                for (column, v) in self.reward_terms.iter_mut().zip(info.reward_terms.values()) {
                    column[i] = v;
                }
            }
        }
    };
}
info_keys!(info_columns);

/// The last observation and info of the envs that ended and were reset at this step
/// ([`crate::env::AutoresetMode::SameStep`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FinalColumns {
    /// The env ended and was reset at this step.
    pub has_final: Vec<bool>,
    /// Final observations, `N × OBS_DIM` row-major (valid where `has_final`).
    pub obs: Vec<f32>,
    /// Final infos (valid where `has_final`).
    pub info: InfoColumns,
}

/// The outputs of every env after a reset or a step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OutputColumns {
    /// Observations, `N × OBS_DIM` row-major.
    pub obs: Vec<f32>,
    /// Rewards.
    pub reward: Vec<f32>,
    /// Terminated flags.
    pub terminated: Vec<bool>,
    /// Truncated flags.
    pub truncated: Vec<bool>,
    /// Infos.
    pub info: InfoColumns,
    /// Final observations and infos, when asked for.
    pub finals: Option<FinalColumns>,
}

impl OutputColumns {
    /// Columns for `n` envs, zero-filled; `finals`: with the final observations and infos.
    /// An [`crate::RmpError::OutOfMemory`] if the memory is not there.
    pub fn zeroed(n: usize, finals: bool) -> Result<Self> {
        let finals = if finals {
            Some(FinalColumns {
                has_final: try_vec("num_envs", n, false)?,
                obs: try_vec("num_envs", n * OBS_DIM, 0.0)?,
                info: InfoColumns::zeroed(n)?,
            })
        } else {
            None
        };
        Ok(Self {
            obs: try_vec("num_envs", n * OBS_DIM, 0.0)?,
            reward: try_vec("num_envs", n, 0.0)?,
            terminated: try_vec("num_envs", n, false)?,
            truncated: try_vec("num_envs", n, false)?,
            info: InfoColumns::zeroed(n)?,
            finals,
        })
    }

    /// The columns of `outs`.
    ///
    /// # Example
    /// ```
    /// use rmp_core::env::{AutoresetMode, BatchEnv, EnvConfig, OutputColumns, OBS_DIM};
    /// let env = BatchEnv::new(EnvConfig::default(), 3, 0, AutoresetMode::NextStep, 1).unwrap();
    /// let c = OutputColumns::gather(env.outputs(), false).unwrap();
    /// assert_eq!(c.obs[OBS_DIM..2 * OBS_DIM], env.outputs()[1].obs);
    /// assert_eq!(c.info.tilt_deg[2], env.outputs()[2].info.tilt_deg);
    /// ```
    pub fn gather(outs: &[EnvOutput], finals: bool) -> Result<Self> {
        let mut c = Self::zeroed(outs.len(), finals)?;
        c.as_mut().write(outs);
        Ok(c)
    }

    /// Number of envs.
    pub fn len(&self) -> usize {
        self.reward.len()
    }

    /// Whether there are no envs.
    pub fn is_empty(&self) -> bool {
        self.reward.is_empty()
    }

    pub(crate) fn as_mut(&mut self) -> ColumnsMut<'_> {
        ColumnsMut {
            obs: &mut self.obs,
            reward: &mut self.reward,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            info: self.info.as_mut(),
            finals: self.finals.as_mut().map(|f| FinalsMut {
                has_final: &mut f.has_final,
                obs: &mut f.obs,
                info: f.info.as_mut(),
            }),
        }
    }
}

pub(crate) struct FinalsMut<'a> {
    has_final: &'a mut [bool],
    obs: &'a mut [f32],
    info: InfoMut<'a>,
}

/// Mutable views of the columns of a run of envs.
pub(crate) struct ColumnsMut<'a> {
    obs: &'a mut [f32],
    reward: &'a mut [f32],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
    info: InfoMut<'a>,
    finals: Option<FinalsMut<'a>>,
}

impl<'a> ColumnsMut<'a> {
    pub(crate) fn len(&self) -> usize {
        self.reward.len()
    }

    /// These columns split into consecutive runs of `run` envs (the last may be shorter).
    pub(crate) fn into_chunks(self, run: usize) -> Vec<Self> {
        let mut rest = self;
        let mut chunks = Vec::with_capacity(rest.len().div_ceil(run));
        while rest.len() > run {
            let (head, tail) = rest.split_at(run);
            chunks.push(head);
            rest = tail;
        }
        chunks.push(rest);
        chunks
    }

    /// The first `k` envs' columns and the rest's.
    pub(crate) fn split_at(self, k: usize) -> (Self, Self) {
        let (o0, o1) = self.obs.split_at_mut(k * OBS_DIM);
        let (r0, r1) = self.reward.split_at_mut(k);
        let (m0, m1) = self.terminated.split_at_mut(k);
        let (u0, u1) = self.truncated.split_at_mut(k);
        let (i0, i1) = self.info.split_at(k);
        let (f0, f1) = match self.finals {
            Some(f) => {
                let (h0, h1) = f.has_final.split_at_mut(k);
                let (o0, o1) = f.obs.split_at_mut(k * OBS_DIM);
                let (i0, i1) = f.info.split_at(k);
                (
                    Some(FinalsMut { has_final: h0, obs: o0, info: i0 }),
                    Some(FinalsMut { has_final: h1, obs: o1, info: i1 }),
                )
            }
            None => (None, None),
        };
        (
            Self { obs: o0, reward: r0, terminated: m0, truncated: u0, info: i0, finals: f0 },
            Self { obs: o1, reward: r1, terminated: m1, truncated: u1, info: i1, finals: f1 },
        )
    }

    /// Copy the records `outs` (as many as this run has envs) into the columns.
    pub(crate) fn write(&mut self, outs: &[EnvOutput]) {
        debug_assert_eq!(outs.len(), self.len());
        for (i, o) in outs.iter().enumerate() {
            self.obs[i * OBS_DIM..(i + 1) * OBS_DIM].copy_from_slice(&o.obs);
            self.reward[i] = o.reward;
            self.terminated[i] = o.terminated;
            self.truncated[i] = o.truncated;
            self.info.set(i, &o.info);
            if let Some(f) = &mut self.finals {
                f.has_final[i] = o.has_final;
                f.obs[i * OBS_DIM..(i + 1) * OBS_DIM].copy_from_slice(&o.final_obs);
                f.info.set(i, &o.final_info);
            }
        }
    }
}
