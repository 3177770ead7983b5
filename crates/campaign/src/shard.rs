//! Deterministic shards: which trials shard K of N runs.
//!
//! Contiguous blocks: shard k of n runs trials [⌊k·T/n⌋, ⌊(k+1)·T/n⌋).
//! Because every trial's randomness depends only on (seed, trial, purpose),
//! the union of the n shards is the single run.

use crate::error::InputError;
use std::fmt;
use std::ops::Range;

/// Shard `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShardSpec {
    pub index: u64,
    pub count: u64,
}

impl fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl ShardSpec {
    pub fn new(index: u64, count: u64, what: &str) -> Result<Self, InputError> {
        if count == 0 {
            return Err(InputError::Argument(format!("{what}: the shard count must be at least 1")));
        }
        if index >= count {
            return Err(InputError::Argument(format!(
                "{what}: shard {index} does not exist in {count} shards (0-based)"
            )));
        }
        Ok(Self { index, count })
    }

    /// Parses `K/N` as given to `--shard`.
    pub fn parse(s: &str) -> Result<Self, InputError> {
        let what = format!("--shard {s}");
        let (k, n) =
            s.split_once('/').ok_or_else(|| InputError::Argument(format!("{what}: expected K/N, e.g. 0/4")))?;
        let k = k.trim().parse().map_err(|_| InputError::Argument(format!("{what}: K must be a whole number")))?;
        let n = n.trim().parse().map_err(|_| InputError::Argument(format!("{what}: N must be a whole number")))?;
        Self::new(k, n, &what)
    }

    /// The shard from the scheduler's environment, when `--shard` is absent:
    /// Slurm arrays (`SLURM_ARRAY_TASK_ID`, with `SLURM_ARRAY_TASK_COUNT` or
    /// `--shards`) or Kubernetes Indexed Jobs (`JOB_COMPLETION_INDEX` with
    /// `--shards`). The count is never guessed from the index.
    pub fn from_env(shards: Option<u64>, env: impl Fn(&str) -> Option<String>) -> Result<Option<Self>, InputError> {
        let parse = |name: &str, v: String| {
            v.trim().parse::<u64>().map_err(|_| InputError::Argument(format!("{name}={v}: not a whole number")))
        };
        let (name, index) = if let Some(v) = env("SLURM_ARRAY_TASK_ID") {
            ("SLURM_ARRAY_TASK_ID", parse("SLURM_ARRAY_TASK_ID", v)?)
        } else if let Some(v) = env("JOB_COMPLETION_INDEX") {
            ("JOB_COMPLETION_INDEX", parse("JOB_COMPLETION_INDEX", v)?)
        } else {
            return match shards {
                Some(_) => Err(InputError::Argument(
                    "--shards: given, but neither --shard nor SLURM_ARRAY_TASK_ID / JOB_COMPLETION_INDEX says which shard to run".into(),
                )),
                None => Ok(None),
            };
        };
        let count = match (shards, name) {
            (Some(n), _) => n,
            (None, "SLURM_ARRAY_TASK_ID") => match env("SLURM_ARRAY_TASK_COUNT") {
                Some(v) => parse("SLURM_ARRAY_TASK_COUNT", v)?,
                None => return Err(InputError::Argument("SLURM_ARRAY_TASK_ID is set: give --shards N".into())),
            },
            _ => return Err(InputError::Argument(format!("{name} is set: give --shards N"))),
        };
        Self::new(index, count, name).map(Some)
    }

    /// The trials of this shard.
    pub fn trial_range(&self, trials: u64) -> Range<u64> {
        let edge = |k: u64| ((k as u128 * trials as u128) / self.count as u128) as u64;
        edge(self.index)..edge(self.index + 1)
    }

    /// `shard=K`, the hive-partition folder name.
    pub fn dir_name(&self) -> String {
        format!("shard={}", self.index)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_trials() {
        for (trials, n) in [(300u64, 1u64), (300, 3), (300, 7), (5, 7), (10_000, 64)] {
            let mut next = 0;
            for k in 0..n {
                let r = ShardSpec::new(k, n, "t").unwrap().trial_range(trials);
                assert_eq!(r.start, next, "{trials} trials, shard {k}/{n}");
                assert!(r.end - r.start <= trials / n + 1);
                next = r.end;
            }
            assert_eq!(next, trials);
        }
    }

    #[test]
    fn parses_and_rejects() {
        assert_eq!(ShardSpec::parse("2/7").unwrap(), ShardSpec { index: 2, count: 7 });
        assert!(ShardSpec::parse("7/7").is_err());
        assert!(ShardSpec::parse("1/0").is_err());
        assert!(ShardSpec::parse("a/3").is_err());
        assert!(ShardSpec::parse("3").is_err());
    }

    #[test]
    fn reads_slurm_and_kubernetes_environments() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| pairs.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
        };
        let s =
            ShardSpec::from_env(None, env(&[("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_COUNT", "4")])).unwrap();
        assert_eq!(s, Some(ShardSpec { index: 3, count: 4 }));
        let s = ShardSpec::from_env(Some(8), env(&[("JOB_COMPLETION_INDEX", "5")])).unwrap();
        assert_eq!(s, Some(ShardSpec { index: 5, count: 8 }));
        assert!(ShardSpec::from_env(None, env(&[("JOB_COMPLETION_INDEX", "5")])).is_err());
        assert!(ShardSpec::from_env(Some(4), env(&[])).is_err());
        assert_eq!(ShardSpec::from_env(None, env(&[])).unwrap(), None);
        assert!(ShardSpec::from_env(Some(4), env(&[("SLURM_ARRAY_TASK_ID", "4")])).is_err());
    }
}
