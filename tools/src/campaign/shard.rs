//! Which shard of a campaign this process runs: `--shard I/N`, or `--shard auto` from a Slurm job
//! array's environment, with `--shards N` for the count.
//!
//! Invariants: shard I of N runs the seeds s of A..B with (s − A) mod N = I, and I < N. With
//! `auto`, I is `SLURM_ARRAY_TASK_ID` as it is (array tasks are shards by number, so an array must
//! be numbered from 0), and N is `--shards` when given. Without it, N is `SLURM_ARRAY_TASK_COUNT`,
//! trusted only when the array is exactly 0..N−1 (`SLURM_ARRAY_TASK_MIN` = 0 and
//! `SLURM_ARRAY_TASK_MAX` = N − 1): re-running one shard (`sbatch --array=3`) gives Slurm a
//! one-task array, whose count says nothing about the campaign's, and is refused, asking for
//! `--shards`. An explicit count is the only fix: no variable of that one-task array knows that the
//! campaign had 4 shards.

use anyhow::Result;
use clap::Args;

use crate::exit::BadInput;

/// `--shard` and `--shards`, the same for `idcfd campaign` and `idcfd sweep`.
#[derive(Debug, Clone, Copy, Args)]
pub struct ShardArgs {
    /// "I/N": run shard I of N (0-based); "auto": shard SLURM_ARRAY_TASK_ID of --shards (or of
    /// SLURM_ARRAY_TASK_COUNT when the array is numbered 0..N-1).
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<ShardArg>,
    /// With --shard auto: the number of shards (needed to re-run one shard alone).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub shards: Option<u64>,
}

impl ShardArgs {
    /// (index, count) of the shard this process runs, from the flags and the Slurm environment.
    pub fn resolve(&self) -> Result<(u64, u64)> {
        resolve(self.shard, self.shards, &|k| std::env::var(k).ok())
    }
}

/// A shard request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShardArg {
    /// Shard `index` of `count`.
    Fixed {
        /// 0-based shard number, below `count`.
        index: u64,
        /// Number of shards the seed range is cut into.
        count: u64,
    },
    /// From the Slurm array environment.
    Auto,
}

/// Parses `--shard`: `I/N` or `auto`.
pub fn parse_shard(s: &str) -> Result<ShardArg, String> {
    if s == "auto" {
        return Ok(ShardArg::Auto);
    }
    let (i, n) = s.split_once('/').ok_or_else(|| format!("`{s}`: expected I/N or auto"))?;
    let index: u64 = i.parse().map_err(|e| format!("`{i}`: {e}"))?;
    let count: u64 = n.parse().map_err(|e| format!("`{n}`: {e}"))?;
    if count == 0 || index >= count {
        return Err(format!("`{s}`: need 0 ≤ I < N"));
    }
    Ok(ShardArg::Fixed { index, count })
}

/// (index, count) of the shard to run; `env` reads an environment variable (`std::env::var` in the
/// binary, a table in tests).
pub fn resolve(
    shard: Option<ShardArg>,
    shards: Option<u64>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Result<(u64, u64)> {
    let bad = |m: String| -> anyhow::Error { BadInput(m).into() };
    match (shard, shards) {
        (None, None) => Ok((0, 1)),
        (None | Some(ShardArg::Fixed { .. }), Some(n)) => {
            Err(bad(format!("--shards {n} goes with --shard auto (--shard I/N names the count itself)")))
        }
        (Some(ShardArg::Fixed { index, count }), None) => Ok((index, count)),
        (Some(ShardArg::Auto), shards) => {
            let var = |k: &str| -> Result<Option<u64>> {
                env(k)
                    .map(|v| v.trim().parse().map_err(|_| bad(format!("{k} = `{v}` is not a whole number"))))
                    .transpose()
            };
            let index = var("SLURM_ARRAY_TASK_ID")?.ok_or_else(|| {
                bad("--shard auto needs SLURM_ARRAY_TASK_ID (set in a job array: sbatch --array=0-N)".into())
            })?;
            if let Some(n) = shards {
                if index >= n {
                    return Err(bad(format!(
                        "SLURM_ARRAY_TASK_ID = {index} is not below --shards {n}: number the array's tasks from 0 (sbatch --array=0-{})",
                        n - 1
                    )));
                }
                return Ok((index, n));
            }
            let count = var("SLURM_ARRAY_TASK_COUNT")?.ok_or_else(|| {
                bad("--shard auto without --shards needs SLURM_ARRAY_TASK_COUNT (set in a job array)".into())
            })?;
            let (min, max) = (var("SLURM_ARRAY_TASK_MIN")?, var("SLURM_ARRAY_TASK_MAX")?);
            let from_zero = count > 0 && min.unwrap_or(0) == 0 && max.unwrap_or(count - 1) == count - 1;
            if !from_zero || index >= count {
                let span = match (min, max) {
                    (Some(lo), Some(hi)) => format!("{lo}-{hi}"),
                    _ => format!("task {index}"),
                };
                return Err(bad(format!(
                    "the job array is {span}, not 0-{} (its {count} task(s) numbered from 0), so its task count is not \
                     the campaign's shard count: pass --shards N (to re-run shard 3 of 4 alone: sbatch --array=3 and \
                     --shards 4)",
                    count.saturating_sub(1)
                )));
            }
            Ok((index, count))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `resolve` with `--shard auto`, `shards` and the Slurm variables `vars`.
    fn auto(shards: Option<u64>, vars: &[(&str, &str)]) -> Result<(u64, u64), String> {
        let env = |k: &str| vars.iter().find(|(n, _)| *n == k).map(|(_, v)| (*v).to_owned());
        resolve(Some(ShardArg::Auto), shards, &env).map_err(|e| {
            assert!(e.downcast_ref::<BadInput>().is_some(), "{e}");
            e.to_string()
        })
    }

    const ARRAY_0_3_TASK_2: [(&str, &str); 4] = [
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "4"),
        ("SLURM_ARRAY_TASK_MIN", "0"),
        ("SLURM_ARRAY_TASK_MAX", "3"),
    ];

    /// What Slurm sets for `sbatch --array=2`, the re-run of one shard.
    const ARRAY_2_ALONE: [(&str, &str); 4] = [
        ("SLURM_ARRAY_TASK_ID", "2"),
        ("SLURM_ARRAY_TASK_COUNT", "1"),
        ("SLURM_ARRAY_TASK_MIN", "2"),
        ("SLURM_ARRAY_TASK_MAX", "2"),
    ];

    #[test]
    fn an_array_from_zero_gives_its_task_and_count() {
        assert_eq!(auto(None, &ARRAY_0_3_TASK_2), Ok((2, 4)));
        assert_eq!(auto(Some(4), &ARRAY_0_3_TASK_2), Ok((2, 4)));
        // Slurm before the MIN/MAX variables: the count alone.
        assert_eq!(auto(None, &ARRAY_0_3_TASK_2[..2]), Ok((2, 4)));
    }

    #[test]
    fn one_shard_re_run_alone_needs_shards_and_then_is_that_shard() {
        let e = auto(None, &ARRAY_2_ALONE).unwrap_err();
        assert!(e.starts_with("the job array is 2-2, not 0-0 (its 1 task(s) numbered from 0)"), "{e}");
        assert!(e.contains("pass --shards N"), "{e}");
        assert_eq!(auto(Some(4), &ARRAY_2_ALONE), Ok((2, 4)));
    }

    #[test]
    fn an_array_not_numbered_from_zero_is_refused_with_the_numbering_to_use() {
        let one_to_four = [
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "4"),
        ];
        let e = auto(None, &one_to_four).unwrap_err();
        assert!(e.starts_with("the job array is 1-4, not 0-3"), "{e}");
        let e = auto(Some(4), &one_to_four).unwrap_err();
        assert_eq!(
            e,
            "SLURM_ARRAY_TASK_ID = 4 is not below --shards 4: number the array's tasks from 0 (sbatch --array=0-3)"
        );
        // A stepped array (0-6:2) has 4 tasks that are not 0..3.
        let stepped = [
            ("SLURM_ARRAY_TASK_ID", "6"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_MAX", "6"),
        ];
        assert!(auto(None, &stepped).unwrap_err().starts_with("the job array is 0-6, not 0-3"));
    }

    #[test]
    fn missing_or_malformed_variables_and_a_stray_shards_are_named() {
        assert!(auto(None, &[]).unwrap_err().contains("needs SLURM_ARRAY_TASK_ID"));
        assert!(
            auto(None, &[("SLURM_ARRAY_TASK_ID", "1")]).unwrap_err().contains("needs SLURM_ARRAY_TASK_COUNT")
        );
        assert_eq!(
            auto(Some(4), &[("SLURM_ARRAY_TASK_ID", "x")]).unwrap_err(),
            "SLURM_ARRAY_TASK_ID = `x` is not a whole number"
        );
        let fixed = Some(ShardArg::Fixed { index: 1, count: 4 });
        let e = resolve(fixed, Some(4), &|_| None).unwrap_err().to_string();
        assert_eq!(e, "--shards 4 goes with --shard auto (--shard I/N names the count itself)");
        assert_eq!(resolve(fixed, None, &|_| None).unwrap(), (1, 4));
        assert_eq!(resolve(None, None, &|_| None).unwrap(), (0, 1));
    }
}
