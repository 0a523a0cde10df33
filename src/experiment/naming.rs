//! The one sanitiser for every name that becomes part of a file or folder name (scenario
//! names, strategies, overridden fields and values): nothing a user writes can leave the
//! output folder, hide a file or break a name across lines.

use super::record::digest;

/// Longest name [`file_part`] returns (bytes), well within the 255 of common file systems.
pub const MAX_FILE_PART: usize = 160;

/// `raw` as a safe part of a file name: ASCII letters, digits and `._+` are kept, every other
/// character (`/`, `\`, spaces, newlines, non-ASCII) becomes `_`; a leading `.` becomes `_`
/// (no hidden files, no `..`); an empty name is `_`. A result longer than [`MAX_FILE_PART`]
/// is cut and ends in `~` and a digest of `raw`, so distinct long names stay distinct.
#[must_use]
pub fn file_part(raw: &str) -> String {
    let mut s: String = raw.chars().map(|c| if c.is_ascii_alphanumeric() || "._+".contains(c) { c } else { '_' }).collect();
    if s.starts_with('.') {
        s.replace_range(..1, "_");
    }
    if s.is_empty() {
        s.push('_');
    }
    if s.len() > MAX_FILE_PART {
        let tag = digest(raw.as_bytes());
        s.truncate(MAX_FILE_PART - tag.len() - 1);
        s.push('~');
        s.push_str(&tag);
    }
    s
}

/// Parts already made safe by [`file_part`] (or joined from such parts with `=`), joined by
/// `-`; a result longer than [`MAX_FILE_PART`] is bounded as [`file_part`] bounds one part.
#[must_use]
pub fn join_parts(parts: &[String]) -> String {
    let stem = parts.join("-");
    if stem.len() > MAX_FILE_PART { file_part(&stem) } else { stem }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_cannot_leave_the_folder_or_span_lines() {
        assert_eq!(file_part("paper-mc"), "paper_mc");
        assert_eq!(file_part("../x"), "_._x");
        assert_eq!(file_part("/etc/passwd"), "_etc_passwd");
        assert_eq!(file_part(".."), "_.");
        assert_eq!(file_part(".hidden"), "_hidden");
        assert_eq!(file_part("a\nb\r\tc"), "a_b__c");
        assert_eq!(file_part("é"), "_");
        assert_eq!(file_part(""), "_");
        assert_eq!(file_part("mismatch_scale=1.0"), "mismatch_scale_1.0");
    }

    #[test]
    fn long_names_are_bounded_and_stay_distinct() {
        let a = file_part(&"x".repeat(1000));
        let b = file_part(&format!("{}y", "x".repeat(999)));
        assert_eq!(a.len(), MAX_FILE_PART);
        assert_ne!(a, b);
        assert!(a.contains('~'));
        let stem = join_parts(&["s".repeat(100), "t".repeat(100)]);
        assert_eq!(stem.len(), MAX_FILE_PART);
        assert_eq!(join_parts(&["paper".into(), "k=v".into(), "seed3".into()]), "paper-k=v-seed3");
    }
}
