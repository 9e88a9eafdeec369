//! `--worlds K` on a batch scheduler or a Dask cluster: one task a world writes that world's
//! trade-off rows (`worlds/tradeoff-world-I-of-K.csv`), a last step merges them into
//! `worlds.md`, byte-identical to one `agvplan experiment --worlds K`.

use super::tradeoff::{self, TradeoffRow};
use super::worlds::{run_some_worlds, run_worlds, worlds_md, WorldsConfig};
use crate::error::{Error, Result};
use crate::io::files::{check_writable, write_new};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The command `worlds.md` is stamped with.
pub fn worlds_command(worlds: usize) -> String {
    format!("agvplan experiment --worlds {worlds}")
}

/// Where world `k` (from 1) of `of` writes its rows in `out_dir`.
pub fn world_file(out_dir: &Path, k: usize, of: usize) -> PathBuf {
    out_dir
        .join("worlds")
        .join(format!("tradeoff-world-{k}-of-{of}.csv"))
}

/// `(k, of)` of a world file's name, `None` when it is not one.
fn world_tag(path: &Path) -> Option<(usize, usize)> {
    let name = path.file_name()?.to_str()?;
    let tag = name.strip_prefix("tradeoff-world-")?.strip_suffix(".csv")?;
    let (k, of) = tag.split_once("-of-")?;
    Some((k.parse().ok()?, of.parse().ok()?))
}

/// Instances a weather group of one world's rows (for the report's text).
fn per_group(rows: &[TradeoffRow]) -> usize {
    let first = rows.first().map(|r| r.group.clone()).unwrap_or_default();
    let mut ids: Vec<u32> = rows
        .iter()
        .filter(|r| r.group == first)
        .map(|r| r.instance)
        .collect();
    ids.sort_unstable();
    ids.dedup();
    ids.len()
}

/// Writes `worlds.md` of `worlds` into `out_dir`; returns its path.
fn write_report(out_dir: &Path, worlds: &[Vec<TradeoffRow>], force: bool) -> Result<PathBuf> {
    let per = worlds.first().map_or(0, |w| per_group(w));
    let text =
        crate::provenance::markdown_stamp(&worlds_command(worlds.len())) + &worlds_md(worlds, per);
    let out = out_dir.join("worlds.md");
    write_new(&out, text.as_bytes(), force)?;
    Ok(out)
}

/// Every world of `config`, then `out_dir/worlds.md`; returns its path.
pub fn write_worlds(
    config: &WorldsConfig,
    out_dir: &Path,
    force: bool,
    progress: &mut dyn FnMut(String),
) -> Result<PathBuf> {
    check_writable(&out_dir.join("worlds.md"), force)?;
    let rows = run_worlds(config, progress)?;
    write_report(out_dir, &rows, force)
}

/// World `k` (from 1) of `config` only, its rows into [`world_file`]; returns the path.
pub fn write_one_world(
    config: &WorldsConfig,
    k: usize,
    out_dir: &Path,
    force: bool,
    progress: &mut dyn FnMut(String),
) -> Result<PathBuf> {
    if k == 0 {
        return Err(Error::setting(
            "world",
            format!("must be 1..={}, got 0", config.worlds),
        ));
    }
    let out = world_file(out_dir, k, config.worlds);
    check_writable(&out, force)?;
    let rows = run_some_worlds(config, &[k - 1], progress)?;
    let dir = out.parent().expect("worlds/ is the parent");
    std::fs::create_dir_all(dir).map_err(|e| Error::Write {
        path: dir.to_path_buf(),
        source: e,
    })?;
    super::runs::write_rows(&out, &rows[0])?;
    Ok(out)
}

/// Merges the world files `files` (every world of one `K` once, any order) into
/// `out_dir/worlds.md`; returns its path.
pub fn merge_worlds(files: &[PathBuf], out_dir: &Path, force: bool) -> Result<PathBuf> {
    let mut by_world = BTreeMap::new();
    let mut count = None;
    for f in files {
        let (k, of) = world_tag(f).ok_or_else(|| {
            Error::setting(
                "worlds",
                format!(
                    "{} is not a world file (tradeoff-world-I-of-K.csv)",
                    f.display()
                ),
            )
        })?;
        if *count.get_or_insert(of) != of || k == 0 || k > of {
            return Err(Error::setting(
                "worlds",
                format!("{}: world {k} of {of} does not fit the others", f.display()),
            ));
        }
        if by_world.insert(k, f.clone()).is_some() {
            return Err(Error::setting(
                "worlds",
                format!("names two files of world {k}"),
            ));
        }
    }
    let of = count.ok_or_else(|| Error::setting("worlds", "name the world files to merge"))?;
    if by_world.len() != of {
        let missing: Vec<String> = (1..=of)
            .filter(|k| !by_world.contains_key(k))
            .map(|k| k.to_string())
            .collect();
        return Err(Error::setting(
            "worlds",
            format!("names no file of world {} of {of}", missing.join(", ")),
        ));
    }
    check_writable(&out_dir.join("worlds.md"), force)?;
    let worlds = by_world
        .values()
        .map(|p| tradeoff::read_rows(p))
        .collect::<Result<Vec<_>>>()?;
    write_report(out_dir, &worlds, force)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn world_files_name_their_world_and_count() {
        let p = world_file(Path::new("out"), 3, 5);
        assert_eq!(p, Path::new("out/worlds/tradeoff-world-3-of-5.csv"));
        assert_eq!(world_tag(&p), Some((3, 5)));
        assert_eq!(world_tag(Path::new("tradeoff-shard-1-of-2.csv")), None);
        assert_eq!(world_tag(Path::new("tradeoff-world-x-of-2.csv")), None);
    }

    #[test]
    fn a_merge_refuses_missing_doubled_and_foreign_files() {
        let dir = std::env::temp_dir().join("agvplan-world-merge-refusals");
        let f = |k: usize, of: usize| world_file(&dir, k, of);
        let err = |files: &[PathBuf]| merge_worlds(files, &dir, true).unwrap_err().to_string();
        assert!(err(&[f(1, 3), f(3, 3)]).contains("names no file of world 2 of 3"));
        assert!(err(&[f(1, 2), f(1, 2)]).contains("names two files of world 1"));
        assert!(err(&[f(1, 2), f(2, 3)]).contains("does not fit"));
        assert!(err(&[dir.join("runs.csv")]).contains("not a world file"));
        assert!(err(&[]).contains("name the world files"));
    }
}
