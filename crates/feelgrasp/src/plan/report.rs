//! The elimination report: every stage with how many items came in, how
//! many went out, the time it took and the commonest reasons it gave for
//! eliminating the rest. This is the paper's process of elimination made
//! visible.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::Serialize;

/// One reason and how many items it eliminated.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Reason {
    /// What was wrong, e.g. `"not in force closure"`.
    pub reason: String,
    /// How many items it eliminated.
    pub count: usize,
}

/// One stage of the pipeline.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct StageReport {
    /// The stage's name, e.g. `restraint`.
    pub name: &'static str,
    /// What the stage counts: `objects`, `contacts`, `tuples`, `palm poses`, ...
    pub unit: &'static str,
    /// Items in.
    pub input: usize,
    /// Items out.
    pub output: usize,
    /// Items not examined because enough grasps were already found (the
    /// expensive stages run best first).
    pub not_tried: usize,
    /// Wall-clock time (s); absent when the plan is made without timings
    /// ([`PlanConfig::timings`](super::PlanConfig::timings)).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seconds: Option<f64>,
    /// Why items were eliminated, commonest first (at most eight).
    pub reasons: Vec<Reason>,
    /// A remark on what the stage did, when its counts need one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// Counts the reasons of one stage while it runs.
#[derive(Debug)]
pub struct StageTally {
    name: &'static str,
    unit: &'static str,
    start: Instant,
    input: usize,
    output: usize,
    not_tried: usize,
    reasons: BTreeMap<String, usize>,
    note: Option<String>,
}

impl StageTally {
    /// Starts timing stage `name` counting `unit`.
    pub fn start(name: &'static str, unit: &'static str) -> StageTally {
        StageTally {
            name,
            unit,
            start: Instant::now(),
            input: 0,
            output: 0,
            not_tried: 0,
            reasons: BTreeMap::new(),
            note: None,
        }
    }

    /// One item came in.
    pub fn take(&mut self, n: usize) {
        self.input += n;
    }

    /// `n` items went out.
    pub fn pass(&mut self, n: usize) {
        self.output += n;
    }

    /// `n` items were eliminated for `reason`.
    pub fn reject(&mut self, reason: impl Into<String>, n: usize) {
        if n > 0 {
            *self.reasons.entry(reason.into()).or_insert(0) += n;
        }
    }

    /// `n` items were left unexamined.
    pub fn skip(&mut self, n: usize) {
        self.not_tried += n;
    }

    /// Sets the stage's remark.
    pub fn note(&mut self, text: impl Into<String>) {
        self.note = Some(text.into());
    }

    /// Merges the counts of a tally kept on another thread.
    pub fn absorb(&mut self, other: &ReasonCounts) {
        for (k, v) in &other.0 {
            *self.reasons.entry(k.clone()).or_insert(0) += v;
        }
    }

    /// The finished stage.
    pub fn finish(self) -> StageReport {
        let reasons = ReasonCounts(self.reasons).commonest();
        StageReport {
            name: self.name,
            unit: self.unit,
            input: self.input,
            output: self.output,
            not_tried: self.not_tried,
            seconds: Some(self.start.elapsed().as_secs_f64()),
            reasons,
            note: self.note,
        }
    }
}

/// Reason counts gathered apart from a [`StageTally`] (per thread).
#[derive(Debug, Default, Clone)]
pub struct ReasonCounts(pub BTreeMap<String, usize>);

impl ReasonCounts {
    /// One item eliminated for `reason`.
    pub fn add(&mut self, reason: &str) {
        self.add_many(reason, 1);
    }

    /// `n` items eliminated for `reason` (none recorded when `n` is 0).
    pub fn add_many(&mut self, reason: &str, n: usize) {
        if n > 0 {
            *self.0.entry(reason.to_string()).or_insert(0) += n;
        }
    }

    /// Adds another set of counts.
    pub fn merge(mut self, other: ReasonCounts) -> ReasonCounts {
        for (k, v) in other.0 {
            *self.0.entry(k).or_insert(0) += v;
        }
        self
    }

    /// The eight commonest reasons, most frequent first (ties in the
    /// reasons' order), as a stage report lists them.
    pub fn commonest(self) -> Vec<Reason> {
        let mut reasons: Vec<Reason> = self
            .0
            .into_iter()
            .map(|(reason, count)| Reason { reason, count })
            .collect();
        reasons.sort_by(|a, b| b.count.cmp(&a.count).then(a.reason.cmp(&b.reason)));
        reasons.truncate(8);
        reasons
    }

    /// All counts.
    pub fn total(&self) -> usize {
        self.0.values().sum()
    }
}

/// The whole report.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PlanReport {
    /// The stages in order.
    pub stages: Vec<StageReport>,
    /// When the plan is empty: the stage that eliminated the last
    /// candidates and its commonest reason.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub empty_because: Option<String>,
    /// Total wall-clock time (s), object analysis excluded; absent without
    /// timings.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seconds: Option<f64>,
}

impl PlanReport {
    /// The explanation of an empty plan: the first stage that let nothing
    /// through, with its commonest reason.
    pub fn explain_empty(stages: &[StageReport]) -> Option<String> {
        let s = stages.iter().find(|s| s.output == 0)?;
        let why = s
            .reasons
            .first()
            .map(|r| r.reason.clone())
            .unwrap_or_else(|| "nothing came in".into());
        Some(format!(
            "stage `{}` eliminated the last {} {}: {why}",
            s.name, s.input, s.unit
        ))
    }
}
