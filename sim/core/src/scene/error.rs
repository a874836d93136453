//! Scene errors: every one names the file, the line (when the key is in the file), the key and
//! the allowed range.

use std::fmt;

/// A scene that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{file}: {message}")]
    Io {
        /// File.
        file: String,
        /// OS message.
        message: String,
    },
    /// A key is out of range or malformed.
    #[error("{}", Located(.file, .line, .key, .message))]
    Invalid {
        /// File.
        file: String,
        /// 1-based line of the key, when found.
        line: Option<usize>,
        /// Dotted key (`effects.contact.restitution`).
        key: String,
        /// What is wrong and what is allowed.
        message: String,
    },
}

struct Located<'a>(&'a String, &'a Option<usize>, &'a String, &'a String);

impl fmt::Display for Located<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.1 {
            Some(l) => write!(f, "{}:{}: {}: {}", self.0, l, self.2, self.3),
            None => write!(f, "{}: {}: {}", self.0, self.2, self.3),
        }
    }
}

impl SceneError {
    /// A semantic error at `section.key`, located in `text` when possible.
    pub fn invalid(
        file: &str,
        text: &str,
        section: &str,
        key: Option<&str>,
        message: impl Into<String>,
    ) -> Self {
        let dotted = match key {
            Some(k) if !section.is_empty() => format!("{section}.{k}"),
            Some(k) => k.to_string(),
            None => section.to_string(),
        };
        Self::Invalid {
            file: file.to_string(),
            line: locate(text, section, key),
            key: dotted,
            message: message.into(),
        }
    }

    /// A TOML syntax or type error, with its line.
    pub fn from_toml(file: &str, text: &str, e: &toml::de::Error) -> Self {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        Self::Invalid {
            file: file.to_string(),
            line,
            key: "scene".into(),
            message: e.message().to_string(),
        }
    }
}

/// 1-based line of `key` inside `[section]` (or of the section header without a key).
pub(crate) fn locate(text: &str, section: &str, key: Option<&str>) -> Option<usize> {
    let mut current = String::new();
    let mut header_line = None;
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if let Some(h) = line.strip_prefix('[') {
            current = h
                .trim_start_matches('[')
                .trim_end_matches(']')
                .trim()
                .to_string();
            if current == section {
                header_line = Some(n + 1);
            }
            continue;
        }
        if current == section {
            if let Some(k) = key {
                let lhs = line.split('=').next().unwrap_or("").trim();
                if lhs == k {
                    return Some(n + 1);
                }
            }
        }
    }
    header_line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locates_keys_in_sections() {
        let t =
            "a = 1\n[effects.contact]\nmodel = \"lsd\"\nrestitution = 2\n[time]\nrestitution = 3\n";
        assert_eq!(locate(t, "effects.contact", Some("restitution")), Some(4));
        assert_eq!(locate(t, "time", Some("restitution")), Some(6));
        assert_eq!(locate(t, "effects.contact", Some("nope")), Some(2));
        let e = SceneError::invalid(
            "s.toml",
            t,
            "effects.contact",
            Some("restitution"),
            "2 is out of range",
        );
        assert_eq!(
            e.to_string(),
            "s.toml:4: effects.contact.restitution: 2 is out of range"
        );
    }
}
