//! One table model, two renderings: aligned plain text for the terminal
//! (`crosswind summarize`) and Markdown for reports, so that the two never
//! disagree about what a summary says.

/// A titled table of preformatted cells. The first `label_columns` columns
/// and the last `trailing_label_columns` are labels (left-aligned); the rest
/// are numbers (right-aligned).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub title: String,
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    pub label_columns: usize,
    pub trailing_label_columns: usize,
}

impl Table {
    pub fn new(title: impl Into<String>, header: &[&str], label_columns: usize) -> Self {
        Self {
            title: title.into(),
            header: header.iter().map(|h| h.to_string()).collect(),
            rows: vec![],
            label_columns,
            trailing_label_columns: 0,
        }
    }

    /// Makes the last `n` columns labels too (a verdict after the numbers).
    pub fn with_trailing_labels(mut self, n: usize) -> Self {
        self.trailing_label_columns = n;
        self
    }

    fn is_label(&self, k: usize) -> bool {
        k < self.label_columns || k + self.trailing_label_columns >= self.header.len()
    }

    pub fn push(&mut self, row: Vec<String>) {
        debug_assert_eq!(
            row.len(),
            self.header.len(),
            "row of {} cells in a {}-column table",
            row.len(),
            self.header.len()
        );
        self.rows.push(row);
    }

    /// The title, then columns padded to their widest cell.
    pub fn plain(&self) -> String {
        let width = |k: usize| {
            self.rows.iter().map(|r| r[k].chars().count()).chain([self.header[k].chars().count()]).max().unwrap_or(0)
        };
        let widths: Vec<usize> = (0..self.header.len()).map(width).collect();
        let line = |cells: &[String]| {
            let mut s = String::new();
            for (k, c) in cells.iter().enumerate() {
                if k > 0 {
                    s.push_str("  ");
                }
                let pad = " ".repeat(widths[k] - c.chars().count());
                if self.is_label(k) {
                    s.push_str(c);
                    s.push_str(&pad);
                } else {
                    s.push_str(&pad);
                    s.push_str(c);
                }
            }
            s.trim_end().to_string() + "\n"
        };
        let mut out = format!("{}\n", self.title);
        out.push_str(&line(&self.header));
        for r in &self.rows {
            out.push_str(&line(r));
        }
        out
    }

    /// The title in bold, then a GitHub-flavoured Markdown table.
    pub fn markdown(&self) -> String {
        let row = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
        let mut out = format!("**{}**\n\n", self.title);
        out.push_str(&row(&self.header));
        let rule: Vec<String> =
            (0..self.header.len()).map(|k| if self.is_label(k) { "---" } else { "---:" }.to_string()).collect();
        out.push_str(&format!("|{}|\n", rule.join("|")));
        for r in &self.rows {
            out.push_str(&row(r));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Table {
        let mut t = Table::new("Peaks", &["law", "trials", "p95"], 1);
        t.push(vec!["aogl".into(), "10000".into(), "7.996".into()]);
        t.push(vec!["vector_field".into(), "3".into(), "12.5".into()]);
        t
    }

    #[test]
    fn plain_aligns_labels_left_and_numbers_right() {
        let text = sample().plain();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "Peaks");
        assert_eq!(lines[1], "law           trials    p95");
        assert_eq!(lines[2], "aogl           10000  7.996");
        assert_eq!(lines[3], "vector_field       3   12.5");
    }

    #[test]
    fn markdown_has_one_row_per_row_and_right_aligned_numbers() {
        let md = sample().markdown();
        assert!(md.starts_with("**Peaks**\n\n| law | trials | p95 |\n|---|---:|---:|\n"), "{md}");
        assert!(md.contains("| vector_field | 3 | 12.5 |\n"), "{md}");
        assert_eq!(md.lines().filter(|l| l.starts_with('|')).count(), 4);
    }

    #[test]
    fn trailing_labels_are_left_aligned() {
        let mut t = Table::new("Rows", &["law", "p95", "verdict"], 1).with_trailing_labels(1);
        t.push(vec!["aogl".into(), "7.996".into(), "ok".into()]);
        t.push(vec!["nlgl".into(), "12.5".into(), "out of range".into()]);
        let text = t.plain();
        assert_eq!(text.lines().nth(2), Some("aogl  7.996  ok"));
        assert_eq!(text.lines().nth(3), Some("nlgl   12.5  out of range"));
        assert!(t.markdown().contains("|---|---:|---|\n"), "{}", t.markdown());
    }
}
