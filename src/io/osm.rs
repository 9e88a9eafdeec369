//! OpenStreetMap extracts (`.osm.pbf`), read with the `osmpbf` crate: the ways whose `highway`
//! tag is in a chosen set, with their tags, and the coordinates of the nodes they use. The
//! graph is built from them by [`crate::terrain::tracks`].

use crate::error::{Error, Location, Result};
use osmpbf::{Element, ElementReader};
use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::Path;

/// The highway types kept by default: where an off-road vehicle drives.
pub const DEFAULT_HIGHWAYS: [&str; 4] = ["track", "path", "service", "unclassified"];

/// The way tags agvplan keeps (the ones that matter off road, and `oneway`).
pub const KEPT_TAGS: [&str; 7] = [
    "highway",
    "surface",
    "tracktype",
    "smoothness",
    "ford",
    "oneway",
    "name",
];

/// An OpenStreetMap way.
#[derive(Debug, Clone, PartialEq)]
pub struct OsmWay {
    /// Its OSM id.
    pub id: i64,
    /// Its nodes in order.
    pub refs: Vec<i64>,
    /// Its tags among [`KEPT_TAGS`].
    pub tags: BTreeMap<String, String>,
}

/// What a PBF extract holds of the chosen highways.
#[derive(Debug, Clone, Default)]
pub struct OsmExtract {
    /// The ways with a chosen `highway` tag, in file order.
    pub ways: Vec<OsmWay>,
    /// Longitude and latitude of every node those ways use that the extract contains.
    pub nodes: HashMap<i64, (f64, f64)>,
    /// Ways with a `highway` tag of another type, skipped.
    pub other_highways: usize,
    /// The file it came from, for messages.
    pub file: Option<std::path::PathBuf>,
}

/// Which highway types to keep: `all` or a list.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HighwayFilter {
    /// Every way with a `highway` tag.
    All,
    /// These types only.
    Only(Vec<String>),
}

impl HighwayFilter {
    /// Parses `all` or a comma-separated list of highway types.
    pub fn parse(text: &str) -> Result<Self> {
        if text.trim().eq_ignore_ascii_case("all") {
            return Ok(Self::All);
        }
        let types: Vec<String> = text
            .split(',')
            .map(|t| t.trim().to_string())
            .filter(|t| !t.is_empty())
            .collect();
        if types.is_empty() {
            return Err(Error::setting(
                "highways",
                "give highway types such as track,path,service, or all",
            ));
        }
        Ok(Self::Only(types))
    }

    fn keeps(&self, highway: &str) -> bool {
        match self {
            Self::All => true,
            Self::Only(t) => t.iter().any(|x| x == highway),
        }
    }
}

impl Default for HighwayFilter {
    fn default() -> Self {
        Self::Only(DEFAULT_HIGHWAYS.iter().map(|s| s.to_string()).collect())
    }
}

/// Bytes a kept way's node reference costs until the graph is built: the reference, the set of
/// wanted nodes, their coordinates, and the graph's nodes and edges (petgraph's links, the
/// edge's geometry and attributes) at about one each a reference.
const BYTES_PER_REF: u64 = 256;

/// Reads the chosen highways of a PBF extract (two passes: the ways, then their nodes); the
/// ways kept may cost at most the run's memory budget ([`crate::memory`]).
pub fn read(path: &Path, filter: &HighwayFilter) -> Result<OsmExtract> {
    let bad = |e: osmpbf::Error| {
        Error::parse(
            Location::new(Some(path.to_path_buf()), None),
            format!("not a readable OpenStreetMap PBF file: {e}"),
        )
    };
    let open = || {
        ElementReader::from_path(path).map_err(|e| match e.kind() {
            osmpbf::ErrorKind::Io(_) => Error::Io {
                path: path.to_path_buf(),
                source: std::io::Error::other(e.to_string()),
            },
            _ => bad(e),
        })
    };
    let mut out = OsmExtract {
        file: Some(path.to_path_buf()),
        ..OsmExtract::default()
    };
    // What the kept ways will cost, counted as they stream by: an extract has no header that
    // says how much it holds, so the budget is checked against what is kept.
    let mut refs_kept = 0u64;
    let budget = crate::memory::limit();
    let mut over_budget = false;
    open()?
        .for_each(|element| {
            if over_budget {
                return;
            }
            if let Element::Way(w) = element {
                let mut tags = BTreeMap::new();
                let mut highway = None;
                for (k, v) in w.tags() {
                    if k == "highway" {
                        highway = Some(v.to_string());
                    }
                    if KEPT_TAGS.contains(&k) {
                        tags.insert(k.to_string(), v.to_string());
                    }
                }
                match highway {
                    Some(h) if filter.keeps(&h) => {
                        let refs: Vec<i64> = w.refs().collect();
                        refs_kept += refs.len() as u64;
                        over_budget = refs_kept.saturating_mul(BYTES_PER_REF) > budget;
                        out.ways.push(OsmWay {
                            id: w.id(),
                            refs,
                            tags,
                        });
                    }
                    Some(_) => out.other_highways += 1,
                    None => {}
                }
            }
        })
        .map_err(bad)?;
    // The count stopped growing once over the budget: this check is the loop's last one.
    if let Err(m) = crate::memory::check(
        refs_kept.saturating_mul(BYTES_PER_REF),
        &format!(
            "the {} ways kept so far ({refs_kept} node references)",
            out.ways.len()
        ),
    ) {
        return Err(Error::parse(
            Location::new(Some(path.to_path_buf()), None),
            format!("{m}; keep fewer highway types (--highways)"),
        ));
    }
    let wanted: HashSet<i64> = out
        .ways
        .iter()
        .flat_map(|w| w.refs.iter().copied())
        .collect();
    let mut nodes = HashMap::with_capacity(wanted.len());
    let mut keep = |id: i64, lon: f64, lat: f64| {
        if wanted.contains(&id) && lon.is_finite() && lat.is_finite() {
            nodes.insert(id, (lon, lat));
        }
    };
    open()?
        .for_each(|element| match element {
            Element::Node(n) => keep(n.id(), n.lon(), n.lat()),
            Element::DenseNode(n) => keep(n.id(), n.lon(), n.lat()),
            _ => {}
        })
        .map_err(bad)?;
    out.nodes = nodes;
    Ok(out)
}
