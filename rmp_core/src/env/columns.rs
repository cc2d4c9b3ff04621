//! The outputs of a batch as columns, one array per quantity, which is how vector-env
//! front ends hand them out (Gymnasium's arrays, SB3's buffers). A batch step can write
//! them while each env's record is still in cache, on the threads that stepped it
//! ([`crate::env::BatchEnv::step_columns`]).

use crate::env::batch::{EnvOutput, StepInfo};
use crate::env::observation::OBS_DIM;
use crate::env::reward::RewardTerms;
use crate::error::{Result, try_vec};

/// The info of every env, one column per key.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InfoColumns {
    /// Tilt from upright (degrees).
    pub tilt_deg: Vec<f64>,
    /// Theorem 1's `V`.
    pub lyapunov: Vec<f64>,
    /// Total energy (J).
    pub energy: Vec<f64>,
    /// Balanced within the success criteria.
    pub is_success: Vec<bool>,
    /// [`crate::env::Termination`] code.
    pub reason: Vec<u8>,
    /// The reward's terms, one column per term in the order of [`RewardTerms::NAMES`].
    pub reward_terms: [Vec<f64>; RewardTerms::COUNT],
}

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

impl InfoColumns {
    fn zeroed(n: usize) -> Result<Self> {
        Ok(Self {
            tilt_deg: try_vec("num_envs", n, 0.0)?,
            lyapunov: try_vec("num_envs", n, 0.0)?,
            energy: try_vec("num_envs", n, 0.0)?,
            is_success: try_vec("num_envs", n, false)?,
            reason: try_vec("num_envs", n, 0)?,
            reward_terms: [
                try_vec("num_envs", n, 0.0)?,
                try_vec("num_envs", n, 0.0)?,
                try_vec("num_envs", n, 0.0)?,
                try_vec("num_envs", n, 0.0)?,
                try_vec("num_envs", n, 0.0)?,
                try_vec("num_envs", n, 0.0)?,
                try_vec("num_envs", n, 0.0)?,
            ],
        })
    }

    fn as_mut(&mut self) -> InfoMut<'_> {
        InfoMut {
            tilt_deg: &mut self.tilt_deg,
            lyapunov: &mut self.lyapunov,
            energy: &mut self.energy,
            is_success: &mut self.is_success,
            reason: &mut self.reason,
            reward_terms: self.reward_terms.each_mut().map(Vec::as_mut_slice),
        }
    }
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

    /// The columns split into consecutive runs of `run` envs (the last may be shorter).
    pub(crate) fn chunks_mut(&mut self, run: usize) -> Vec<ColumnsMut<'_>> {
        let mut rest = self.as_mut();
        let mut chunks = Vec::with_capacity(rest.len().div_ceil(run));
        while rest.len() > run {
            let (head, tail) = rest.split_at(run);
            chunks.push(head);
            rest = tail;
        }
        chunks.push(rest);
        chunks
    }
}

pub(crate) struct InfoMut<'a> {
    tilt_deg: &'a mut [f64],
    lyapunov: &'a mut [f64],
    energy: &'a mut [f64],
    is_success: &'a mut [bool],
    reason: &'a mut [u8],
    reward_terms: [&'a mut [f64]; RewardTerms::COUNT],
}

impl<'a> InfoMut<'a> {
    fn split_at(self, k: usize) -> (Self, Self) {
        let (t0, t1) = self.tilt_deg.split_at_mut(k);
        let (l0, l1) = self.lyapunov.split_at_mut(k);
        let (e0, e1) = self.energy.split_at_mut(k);
        let (s0, s1) = self.is_success.split_at_mut(k);
        let (r0, r1) = self.reason.split_at_mut(k);
        let [a, b, c, d, e, f, g] = self.reward_terms.map(|t| t.split_at_mut(k));
        (
            Self {
                tilt_deg: t0,
                lyapunov: l0,
                energy: e0,
                is_success: s0,
                reason: r0,
                reward_terms: [a.0, b.0, c.0, d.0, e.0, f.0, g.0],
            },
            Self {
                tilt_deg: t1,
                lyapunov: l1,
                energy: e1,
                is_success: s1,
                reason: r1,
                reward_terms: [a.1, b.1, c.1, d.1, e.1, f.1, g.1],
            },
        )
    }

    #[inline]
    fn set(&mut self, i: usize, info: &StepInfo) {
        self.tilt_deg[i] = info.tilt_deg;
        self.lyapunov[i] = info.lyapunov;
        self.energy[i] = info.energy;
        self.is_success[i] = info.is_success;
        self.reason[i] = info.reason as u8;
        for (column, v) in self.reward_terms.iter_mut().zip(info.reward_terms.values()) {
            column[i] = v;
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
    fn len(&self) -> usize {
        self.reward.len()
    }

    fn split_at(self, k: usize) -> (Self, Self) {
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
