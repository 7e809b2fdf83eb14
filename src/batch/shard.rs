//! `--shard i/N` and `--merge FILES…`: a population run split over processes or machines
//! (GNU parallel, a Slurm array job) and combined into exactly the report one run prints.

use std::{io::Write, path::PathBuf};

use super::{BatchError, io_error};
use crate::{
    population::PopulationResult,
    report::shard::{self, SCHEMA, ShardFile, ShardMember},
    study::Study,
};

/// Shard `i` of `n` (from 1) of a population run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, from 1.
    pub index: usize,
    /// Shards in all.
    pub of: usize,
}

impl Shard {
    /// `i/N` with `1 ≤ i ≤ N`.
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || format!("must be i/N with 1 ≤ i ≤ N, such as 1/4, but is {s:?}");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, of) = (
            i.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if index == 0 || index > of {
            return Err(bad());
        }
        Ok(Self { index, of })
    }
}

/// The sweep index a population run reports `at_td` at: the sweep's most aggressive.
fn index(s: &Study) -> usize {
    s.sweep_values().len().saturating_sub(1)
}

/// Run shard `sh` of preset `id`'s population (`count` members) and write its file.
pub fn write(
    id: &str,
    study: &Study,
    count: usize,
    sh: Shard,
    out: &mut dyn Write,
) -> Result<(), BatchError> {
    let Some(pop) = study.population() else {
        return Err(BatchError::Usage(format!(
            "--shard: {id} declares no population"
        )));
    };
    let range = shard::slice(sh.index, sh.of, count);
    let members = crate::population::PopulationRun::new(study, pop).members(range, index(study));
    let file = ShardFile {
        schema: SCHEMA.to_string(),
        version: env!("CARGO_PKG_VERSION").to_string(),
        preset: id.to_string(),
        fingerprint: shard::fingerprint(study, count),
        shard: sh.index,
        shards: sh.of,
        count,
        index: index(study),
        members: members.iter().map(ShardMember::new).collect(),
    };
    let text = serde_json::to_string(&file).map_err(|source| BatchError::Encode {
        what: "the shard",
        source,
    })?;
    out.write_all(text.as_bytes())
        .and_then(|()| out.write_all(b"\n"))
        .map_err(io_error)
}

/// Read shard files and merge them for preset `id` with `count` members.
pub fn merge(
    id: &str,
    study: &Study,
    count: usize,
    files: &[PathBuf],
) -> Result<PopulationResult, BatchError> {
    let mut merged = shard::Merger::new(id, study, count);
    for f in files {
        let name = f.display().to_string();
        let text = crate::io::read_regular(f, crate::limits::MAX_SHARD_BYTES)
            .map_err(|e| BatchError::Usage(format!("--merge: {name}: {e}")))?;
        let file: ShardFile = serde_json::from_str(&text).map_err(|e| {
            BatchError::Usage(format!(
                "--merge: {name}: not a seekbench shard ({e}); write shards with --shard i/N"
            ))
        })?;
        drop(text);
        merged
            .add(&name, &file)
            .map_err(|e| BatchError::Usage(format!("--merge: {e}")))?;
    }
    merged
        .finish()
        .map_err(|e| BatchError::Usage(format!("--merge: {e}")))
}
