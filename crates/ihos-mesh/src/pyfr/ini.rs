//! The INI text PyFR stores in a solution's `config` and `stats` datasets (Python's
//! `configparser` format: `[section]`, `key = value`, `;` and `#` comments).

use std::collections::BTreeMap;

/// Sections of keys and values, as written.
#[derive(Debug, Default)]
pub struct Ini {
    sections: BTreeMap<String, BTreeMap<String, String>>,
}

impl Ini {
    /// Parses `text`; lines that are neither a section, a key nor a comment are ignored, as
    /// are keys before the first section.
    pub fn parse(text: &str) -> Self {
        let mut ini = Ini::default();
        let mut section: Option<String> = None;
        for line in text.lines().map(str::trim) {
            if line.is_empty() || line.starts_with(';') || line.starts_with('#') {
                continue;
            }
            if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                section = Some(name.trim().to_owned());
                ini.sections.entry(name.trim().to_owned()).or_default();
            } else if let (Some(s), Some((k, v))) = (&section, line.split_once(['=', ':'])) {
                ini.sections
                    .entry(s.clone())
                    .or_default()
                    .insert(k.trim().to_owned(), v.trim().to_owned());
            }
        }
        ini
    }

    /// The value of `key` in `section`.
    pub fn get(&self, section: &str, key: &str) -> Option<&str> {
        self.sections.get(section)?.get(key).map(String::as_str)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_keys_and_comments() {
        let ini = Ini::parse(
            "; top\nstray = 1\n[solver]\nsystem = euler\norder=4\n# c\n[constants]\ngamma : 1.4\n",
        );
        assert_eq!(ini.get("solver", "system"), Some("euler"));
        assert_eq!(ini.get("solver", "order"), Some("4"));
        assert_eq!(ini.get("constants", "gamma"), Some("1.4"));
        assert_eq!(ini.get("solver", "stray"), None);
        assert_eq!(ini.get("none", "order"), None);
    }
}
