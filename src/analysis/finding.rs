//! Findings and the report they make up.

use super::{Expect, StorageAdvice};
use crate::volume::Volume;
use serde::{Deserialize, Serialize};

/// How much a finding matters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Severity {
    /// A measurement worth knowing; nothing is wrong.
    Info,
    /// Probably a mistake, or a waste.
    Warn,
    /// The data is wrong for its declared use.
    Error,
}

/// One result of a check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Finding {
    /// Stable identifier, e.g. `vector-length`.
    pub id: String,
    /// How much it matters.
    pub severity: Severity,
    /// What was measured, in words.
    pub message: String,
    /// The measured value.
    pub value: f64,
    /// The threshold the value was held to.
    pub threshold: f64,
    /// The worst voxel, where the finding has a place.
    pub voxel: Option<[u32; 3]>,
    /// What to do about it.
    pub advice: String,
}

impl Finding {
    /// A finding; severity decided by the caller.
    pub fn new(id: &str, severity: Severity, message: String, value: f64, threshold: f64) -> Self {
        Self {
            id: id.to_string(),
            severity,
            message,
            value,
            threshold,
            voxel: None,
            advice: String::new(),
        }
    }

    /// Attach the worst voxel.
    pub fn at(mut self, voxel: [u32; 3]) -> Self {
        self.voxel = Some(voxel);
        self
    }

    /// Attach advice.
    pub fn advise(mut self, advice: impl Into<String>) -> Self {
        self.advice = advice.into();
        self
    }
}

/// Everything `check` found.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Report {
    /// Findings, most severe first.
    pub findings: Vec<Finding>,
    /// One line: counts by severity and what the volume was checked as.
    pub summary: String,
    /// The kind of data it was checked as.
    pub expect: Expect,
    /// The storage advisor's result.
    pub storage: StorageAdvice,
}

impl Report {
    pub(super) fn new(
        v: &Volume,
        expect: Expect,
        mut findings: Vec<Finding>,
        storage: StorageAdvice,
    ) -> Self {
        findings.sort_by_key(|f| std::cmp::Reverse(f.severity));
        let count = |s| findings.iter().filter(|f| f.severity == s).count();
        let from = match &v.recipe {
            Some(r) if Expect::of_kind(r.kind()) == Some(expect) => {
                format!(" (the recipe's {})", r.kind())
            }
            _ => String::new(),
        };
        let summary = format!(
            "{} {} {}ch checked as {:?}{from}: {} error(s), {} warning(s), {} note(s)",
            v.dims(),
            v.sample_type(),
            v.channels,
            expect,
            count(Severity::Error),
            count(Severity::Warn),
            count(Severity::Info)
        );
        Self {
            findings,
            summary,
            expect,
            storage,
        }
    }

    /// The most severe finding's severity, if any.
    pub fn worst(&self) -> Option<Severity> {
        self.findings.iter().map(|f| f.severity).max()
    }

    /// The finding with this id, if any.
    pub fn get(&self, id: &str) -> Option<&Finding> {
        self.findings.iter().find(|f| f.id == id)
    }
}
