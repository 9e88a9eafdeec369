//! The experiment's two protocols, and the tables that put them side by side.
//!
//! - **new-map**: the learners are trained on simulations over the world's eight training maps
//!   ([`super::world::training_maps`]); the benchmark map is never seen in training. What a
//!   learner captures here, it learned.
//! - **same-map** (the paper's): training simulations and benchmark missions on one graph. A
//!   learner may also have memorised the map's edges, which `max_slope` and `distance` identify.
//!
//! Each protocol's runs, tables and pictures go to a folder of its own (`new-map/`,
//! `same-map/`); Table 1, Table 2, the probes and the trade-off table are then joined into one
//! file each, new-map first.

use super::pipeline::ExperimentConfig;
use crate::error::{Error, Result};
use crate::io::files::write_new;
use std::path::{Path, PathBuf};

/// A protocol of the experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Protocol {
    /// Learners trained on other maps.
    NewMap,
    /// Learners trained on the benchmark map (the paper's protocol).
    SameMap,
}

pub use super::learners::LEARNERS;

impl Protocol {
    /// Both, in table order (new-map first).
    pub const ALL: [Protocol; 2] = [Protocol::NewMap, Protocol::SameMap];

    /// `new-map` or `same-map`: the folder of its outputs.
    pub fn name(self) -> &'static str {
        match self {
            Protocol::NewMap => "new-map",
            Protocol::SameMap => "same-map",
        }
    }

    /// The protocol named `text`.
    pub fn parse(text: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == text)
            .ok_or_else(|| {
                Error::setting("protocol", format!("'{text}' is not new-map or same-map"))
            })
    }

    /// One sentence for the tables.
    pub fn description(self) -> &'static str {
        match self {
            Protocol::NewMap => {
                "learners trained on simulations over eight other maps (six other windows of \
                 the DEM, two procedural terrains); the benchmark map is never seen in training"
            }
            Protocol::SameMap => {
                "the paper's protocol: learners trained on simulations over the benchmark map \
                 itself, so they may have memorised its edges"
            }
        }
    }

    /// Where the protocol's model files live below `results`: `results/new-map/` for the
    /// new-map learners, `results/` itself for the same-map ones (the default dataset's).
    pub fn model_dir(self, results: &Path) -> PathBuf {
        match self {
            Protocol::NewMap => results.join(self.name()),
            Protocol::SameMap => results.to_path_buf(),
        }
    }

    /// The protocol's experiment: `base` with the protocol's learners (those of [`LEARNERS`]
    /// whose model file exists, in that order) and metrics from `results`, writing to
    /// `base.out_dir/NAME`.
    pub fn config(self, base: &ExperimentConfig, results: &Path) -> Result<ExperimentConfig> {
        let dir = self.model_dir(results);
        let learners: Vec<(String, PathBuf)> = LEARNERS
            .iter()
            .map(|(name, stem)| (name.to_string(), dir.join(format!("model-{stem}.json"))))
            .filter(|(_, p)| p.exists())
            .collect();
        if learners.is_empty() {
            return Err(Error::setting(
                "protocol",
                format!(
                    "{}: no model files in {} (train them first: scripts/reproduce.sh)",
                    self.name(),
                    dir.display()
                ),
            ));
        }
        Ok(ExperimentConfig {
            learners,
            metrics: [
                dir.join("metrics-mlp.json"),
                dir.join("metrics-logistic.json"),
            ],
            out_dir: base.out_dir.join(self.name()),
            ..base.clone()
        })
    }
}

/// One level deeper: `# ` -> `## ` on every heading line.
fn demote(text: &str) -> String {
    text.lines()
        .map(|l| {
            if l.starts_with('#') {
                format!("#{l}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The tables joined across protocols: each Markdown file of every protocol folder in `dir`
/// under a heading of its protocol (new-map first), each CSV with a leading `protocol`
/// column. Protocols without outputs are left out; returns the files written.
pub fn write_joined_tables(dir: &Path, force: bool) -> Result<Vec<PathBuf>> {
    let present: Vec<Protocol> = Protocol::ALL
        .into_iter()
        .filter(|p| dir.join(p.name()).join("table1.md").exists())
        .collect();
    let mut written = Vec::new();
    if present.is_empty() {
        return Ok(written);
    }
    for (name, title) in [
        ("table1.md", "Table 1"),
        ("table2.md", "Table 2"),
        ("probes.md", "PCMCO probes"),
        ("tradeoff.md", "Trade-off curves"),
    ] {
        let mut out = crate::provenance::markdown_stamp(super::pipeline::EXPERIMENT);
        out.push_str(&format!(
            "# {title}, by protocol\n\nGenerated by `agvplan experiment`; each protocol's own \
             file is in its folder.\n"
        ));
        for p in &present {
            let text = crate::io::files::read_text(&dir.join(p.name()).join(name))?;
            out.push_str(&format!(
                "\n# Protocol {}: {}\n\n{}\n",
                p.name(),
                p.description(),
                demote(crate::provenance::strip_stamp(&text))
            ));
        }
        let path = dir.join(name);
        write_new(&path, out.as_bytes(), force)?;
        written.push(path);
    }
    for name in ["table1.csv", "table2.csv", "tradeoff.csv"] {
        let mut out = crate::provenance::csv_stamp(super::pipeline::EXPERIMENT);
        for (k, p) in present.iter().enumerate() {
            let text = crate::io::files::read_text(&dir.join(p.name()).join(name))?;
            for (i, line) in crate::provenance::strip_stamp(&text).lines().enumerate() {
                if i == 0 {
                    if k == 0 {
                        out.push_str(&format!("protocol,{line}\n"));
                    }
                } else {
                    out.push_str(&format!("{},{line}\n", p.name()));
                }
            }
        }
        let path = dir.join(name);
        write_new(&path, out.as_bytes(), force)?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn protocols_round_trip_and_headings_demote() {
        for p in Protocol::ALL {
            assert_eq!(Protocol::parse(p.name()).unwrap(), p);
        }
        assert!(Protocol::parse("other").is_err());
        assert_eq!(demote("# A\ntext\n## B"), "## A\ntext\n### B");
    }
}
