//! Text from the user's inputs (labels, names, file names) made safe where it is written:
//! HTML and SVG text and attributes, and Markdown table cells.

/// `text` with the five characters that HTML and XML give meaning (`& < > " '`) replaced by
/// their character references, so it reads as text in an element or a quoted attribute.
///
/// ```
/// use agvplan::plot::escape::html;
/// assert_eq!(html("<b>\"w1\" & 'w2'</b>"), "&lt;b&gt;&quot;w1&quot; &amp; &#39;w2&#39;&lt;/b&gt;");
/// ```
pub fn html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// `text` as one Markdown table cell that renders as the same text: control characters
/// (newlines, tabs) become spaces, `|` and Markdown's emphasis, code and link characters are
/// backslash-escaped, and `& < >` become character references (no HTML passes).
///
/// ```
/// use agvplan::plot::escape::markdown_cell;
/// assert_eq!(markdown_cell("a|b\n<i>*c*</i>"), "a\\|b &lt;i&gt;\\*c\\*&lt;/i&gt;");
/// ```
pub fn markdown_cell(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '|' | '\\' | '*' | '_' | '`' | '[' | ']' => {
                out.push('\\');
                out.push(c);
            }
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    out
}
