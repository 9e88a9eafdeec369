//! Where a result file comes from: the first line of every result file names the command
//! that wrote it and the agvplan version and commit ([`crate::VERSION`]), so a figure can be
//! traced to its code. In Markdown the line is an HTML comment (invisible where the Markdown is
//! rendered), in CSV a `#` line (`pandas.read_csv(path, comment="#")`, and agvplan's own
//! readers skip it), in JSON a leading `"written_by"` member. Pictures carry none: each is
//! drawn from a stamped table beside it.
//! `scripts/check_results.sh` ignores the commit in it when it compares a fresh run with the
//! committed results (the results are committed after the code that wrote them).

/// How a Markdown stamp begins.
const PREFIX: &str = "<!-- Written by `";

/// How a CSV stamp begins.
const CSV_PREFIX: &str = "# Written by `";

/// The command whose files `agvplan experiment` and `agvplan merge` stamp (a merge writes
/// byte for byte what one unsharded run writes).
pub const EXPERIMENT: &str = "agvplan experiment";

/// Who wrote a file: `` `command` with agvplan 0.2.0 (commit ...)``.
pub fn written_by(command: &str) -> String {
    format!("`{command}` with agvplan {}", crate::VERSION)
}

/// The stamp line (with its newline) for a file that `command` wrote, such as
/// `agvplan experiment`.
///
/// ```
/// let line = agvplan::provenance::markdown_stamp("agvplan experiment");
/// assert!(line.starts_with("<!-- Written by `agvplan experiment` with agvplan "));
/// assert_eq!(agvplan::provenance::strip_stamp(&format!("{line}# Table")), "# Table");
/// ```
pub fn markdown_stamp(command: &str) -> String {
    format!("<!-- Written by {}. -->\n", written_by(command))
}

/// The stamp line (with its newline) for a CSV file that `command` wrote.
///
/// ```
/// let line = agvplan::provenance::csv_stamp("agvplan experiment");
/// assert!(line.starts_with("# Written by `agvplan experiment` with agvplan "));
/// assert_eq!(agvplan::provenance::strip_stamp(&format!("{line}a,b\n")), "a,b\n");
/// ```
pub fn csv_stamp(command: &str) -> String {
    format!("# Written by {}.\n", written_by(command))
}

/// A JSON object's text (compact or pretty, as `serde_json` writes it) with a leading
/// `"written_by"` member naming `command`; any other text is returned as it is.
///
/// ```
/// let text = agvplan::provenance::json_stamped("agvplan train", "{\"a\":1}");
/// let v: serde_json::Value = serde_json::from_str(&text).unwrap();
/// assert!(v["written_by"].as_str().unwrap().starts_with("`agvplan train` with agvplan "));
/// assert_eq!(v["a"], 1);
/// ```
pub fn json_stamped(command: &str, object: &str) -> String {
    let member = serde_json::to_string(&written_by(command)).expect("a string serialises");
    let Some(rest) = object.strip_prefix('{') else {
        return object.to_string();
    };
    if rest.trim_start().starts_with('}') {
        return format!("{{\"written_by\":{member}{rest}");
    }
    match rest.strip_prefix('\n') {
        // Pretty: the member on a line of its own, indented as serde_json indents.
        Some(body) => format!("{{\n  \"written_by\": {member},\n{body}"),
        None => format!("{{\"written_by\":{member},{rest}"),
    }
}

/// `text` without its stamp line, if it has one (to embed one result file in another, or to
/// read a stamped CSV).
pub fn strip_stamp(text: &str) -> &str {
    if text.starts_with(PREFIX) || text.starts_with(CSV_PREFIX) {
        text.split_once('\n').map_or("", |(_, rest)| rest)
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stamp_names_the_command_and_the_commit() {
        let s = markdown_stamp("agvplan bench tsplib");
        assert!(s.contains("`agvplan bench tsplib`"), "{s}");
        assert!(s.contains(&format!("(commit {})", crate::COMMIT)), "{s}");
        assert!(s.ends_with(" -->\n"));
    }

    #[test]
    fn a_json_stamp_leads_and_keeps_the_object() {
        for text in ["{}", "{\"a\":[1,2]}", "{\n  \"a\": 1\n}\n"] {
            let stamped = json_stamped("agvplan calibrate", text);
            assert!(stamped.starts_with("{"), "{stamped}");
            let v: serde_json::Value = serde_json::from_str(&stamped).unwrap();
            let mut w: serde_json::Value = serde_json::from_str(text).unwrap();
            w["written_by"] = v["written_by"].clone();
            assert_eq!(v, w);
            let first = stamped.find('"').unwrap();
            assert!(stamped[first..].starts_with("\"written_by\""), "{stamped}");
        }
        assert_eq!(json_stamped("x", "[1]"), "[1]");
    }

    #[test]
    fn only_a_stamp_is_stripped() {
        assert_eq!(strip_stamp("# comment\na,b\n"), "# comment\na,b\n");
        let csv = format!("{}a,b\n", csv_stamp("x"));
        assert_eq!(strip_stamp(&csv), "a,b\n");
        assert_eq!(strip_stamp("# Title\nbody"), "# Title\nbody");
        let stamped = format!("{}# Title\n", markdown_stamp("x"));
        assert_eq!(strip_stamp(&stamped), "# Title\n");
    }
}
