//! Topic names: key expressions `grains/<run_id>/<stream>` (ARCHITECTURE "The stream is the
//! product"). Topics come only from these constructors; patterns allow `*` for one segment and
//! `**` for any number, as zenoh key expressions do.

use std::fmt;

/// The streams a run publishes.
pub mod streams {
    /// Run description, sent first and on request.
    pub const RUN_START: &str = "run/start";
    /// Particle frames.
    pub const PARTICLES: &str = "frame/particles";
    /// Fluid frames.
    pub const FLUID: &str = "frame/fluid";
    /// Contact events.
    pub const CONTACTS: &str = "events/contacts";
    /// Full state for resume.
    pub const CHECKPOINT: &str = "checkpoint";
    /// How the run ended.
    pub const RUN_END: &str = "run/end";
    /// Log lines.
    pub const LOG: &str = "log";
    /// Prefix of analyzer outputs (`analysis/<name>`).
    pub const ANALYSIS: &str = "analysis";
}

/// One concrete topic.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Topic {
    run_id: String,
    stream: String,
}

/// A topic name that is not `grains/<run_id>/<stream>` with safe segments.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("'{0}' is not a grains topic (grains/<run_id>/<stream>, segments of [A-Za-z0-9_.-])")]
pub struct TopicError(pub String);

fn safe(seg: &str) -> bool {
    !seg.is_empty()
        && seg
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

impl Topic {
    /// `grains/<run_id>/<stream>`.
    pub fn new(run_id: &str, stream: &str) -> Result<Self, TopicError> {
        let t = Self {
            run_id: run_id.to_string(),
            stream: stream.to_string(),
        };
        if safe(run_id) && stream.split('/').all(safe) {
            Ok(t)
        } else {
            Err(TopicError(t.key()))
        }
    }

    /// `analysis/<name>` of a run.
    pub fn analysis(run_id: &str, name: &str) -> Result<Self, TopicError> {
        Self::new(run_id, &format!("{}/{name}", streams::ANALYSIS))
    }

    /// Parses a full key.
    pub fn parse(key: &str) -> Result<Self, TopicError> {
        let mut it = key.splitn(3, '/');
        match (it.next(), it.next(), it.next()) {
            (Some("grains"), Some(run), Some(stream)) => Self::new(run, stream),
            _ => Err(TopicError(key.to_string())),
        }
    }

    /// Run id.
    pub fn run_id(&self) -> &str {
        &self.run_id
    }

    /// Stream part (`frame/particles`).
    pub fn stream(&self) -> &str {
        &self.stream
    }

    /// Full key `grains/<run_id>/<stream>`.
    pub fn key(&self) -> String {
        format!("grains/{}/{}", self.run_id, self.stream)
    }
}

impl fmt::Display for Topic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.key())
    }
}

/// A key pattern with `*` (one segment) and `**` (any number of segments).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct TopicPattern(String);

impl TopicPattern {
    /// A pattern over full keys, e.g. `grains/*/frame/particles`.
    pub fn new(pattern: &str) -> Self {
        Self(pattern.to_string())
    }

    /// `grains/<run>/<stream>` where `run` may be `*`.
    pub fn run_stream(run: &str, stream: &str) -> Self {
        Self(format!("grains/{run}/{stream}"))
    }

    /// The pattern text (a zenoh key expression).
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// True when `key` matches.
    pub fn matches(&self, key: &str) -> bool {
        fn m(p: &[&str], k: &[&str]) -> bool {
            match (p.first(), k.first()) {
                (None, None) => true,
                (Some(&"**"), _) => m(&p[1..], k) || (!k.is_empty() && m(p, &k[1..])),
                (Some(&"*"), Some(_)) => m(&p[1..], &k[1..]),
                (Some(a), Some(b)) if a == b => m(&p[1..], &k[1..]),
                _ => false,
            }
        }
        let p: Vec<&str> = self.0.split('/').collect();
        let k: Vec<&str> = key.split('/').collect();
        m(&p, &k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_patterns() {
        let t = Topic::new("r1", streams::PARTICLES).unwrap();
        assert_eq!(t.key(), "grains/r1/frame/particles");
        assert_eq!(Topic::parse(&t.key()).unwrap(), t);
        assert!(Topic::new("bad id", "log").is_err());
        assert!(TopicPattern::new("grains/*/frame/particles").matches(&t.key()));
        assert!(TopicPattern::new("grains/r1/**").matches(&t.key()));
        assert!(!TopicPattern::new("grains/r2/**").matches(&t.key()));
        assert!(!TopicPattern::new("grains/*/frame").matches(&t.key()));
    }
}
