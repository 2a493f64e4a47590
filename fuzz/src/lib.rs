//! # phsv-fuzz — mutation fuzzing of the readers of user files
//!
//! Every reader a user's file reaches (parameter TOML and `--set`, CSV tables, HDF5,
//! MATLAB v5, measured loops) is fed mutated copies of its seeds ([`targets`]): the
//! campaign ([`run`]) counts the inputs, keeps in its corpus those that reach a refusal
//! not seen before (the refusal's first words are the feedback), and fails on a panic,
//! on an input that takes longer than its bound, or on a result that reads but is not
//! finite. `cargo run --release -p phsv-fuzz -- all --runs 1000000` is the long run; the
//! tests run a short one.
#![warn(missing_docs)]

pub mod model;
pub mod mutate;
pub mod targets;

use mutate::{Rng, mutate};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};
use targets::Target;

/// What a campaign found.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Inputs read.
    pub runs: u64,
    /// Inputs read successfully.
    pub accepted: u64,
    /// Distinct refusals (first words) and how often each was met.
    pub refusals: BTreeMap<String, u64>,
    /// Inputs that panicked: (message, input).
    pub panics: Vec<(String, Vec<u8>)>,
    /// Inputs that read but gave a non-finite or inconsistent result: (message, input).
    pub wrong: Vec<(String, Vec<u8>)>,
    /// Slowest input.
    pub slowest: Duration,
    /// Inputs slower than the bound: (time, input).
    pub slow: Vec<(Duration, Vec<u8>)>,
    /// Corpus size at the end (seeds plus inputs that reached a new refusal).
    pub corpus: usize,
    /// Wall time of the campaign.
    pub elapsed: Duration,
}

impl Report {
    /// No panic, no wrong result, no input over its bound.
    pub fn clean(&self) -> bool {
        self.panics.is_empty() && self.wrong.is_empty() && self.slow.is_empty()
    }
}

/// Largest corpus kept (older entries are replaced at random beyond it).
pub const MAX_CORPUS: usize = 512;
/// Largest input tried, bytes.
pub const MAX_INPUT: usize = 1 << 20;

/// Run `runs` mutated inputs of `target` from generator seed `seed`; an input taking
/// longer than `bound` is recorded as slow. Panics are caught (the panic hook is
/// silenced for the campaign and restored after).
pub fn run(
    target: &Target,
    runs: u64,
    seed: u64,
    bound: Duration,
    mut progress: impl FnMut(u64),
) -> Report {
    let mut rng = Rng::new(seed);
    let mut corpus: Vec<Vec<u8>> = (target.seeds)();
    let mut report = Report::default();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let start = Instant::now();
    // The seeds themselves first.
    let seeds = corpus.clone();
    let inputs = seeds
        .into_iter()
        .map(Some)
        .chain(std::iter::repeat_with(|| None));
    for (k, given) in inputs.enumerate().take(runs as usize) {
        let input = given.unwrap_or_else(|| {
            let a = rng.below(corpus.len());
            let b = rng.below(corpus.len());
            let mut m = mutate(&mut rng, &corpus[a], &corpus[b], target.text);
            m.truncate(MAX_INPUT);
            m
        });
        let t0 = Instant::now();
        let outcome = std::panic::catch_unwind(|| (target.read)(&input));
        let dt = t0.elapsed();
        report.runs += 1;
        report.slowest = report.slowest.max(dt);
        if dt > bound {
            report.slow.push((dt, input.clone()));
        }
        match outcome {
            Ok(Ok(())) => report.accepted += 1,
            Ok(Err(sig))
                if sig.starts_with("table read but")
                    || sig.starts_with("loop read with")
                    || sig.starts_with("round trip")
                    || sig.starts_with("not printable")
                    || sig.starts_with("invariant:") =>
            {
                report.wrong.push((sig, input));
            }
            Ok(Err(sig)) => {
                let n = report.refusals.entry(sig).or_insert(0);
                *n += 1;
                if *n == 1 {
                    if corpus.len() < MAX_CORPUS {
                        corpus.push(input);
                    } else {
                        let i = rng.below(MAX_CORPUS);
                        corpus[i] = input;
                    }
                }
            }
            Err(payload) => {
                let msg = payload
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_else(|| "panic".into());
                report.panics.push((msg, input));
            }
        }
        if k.is_multiple_of(1000) {
            progress(k as u64);
        }
    }
    std::panic::set_hook(hook);
    report.corpus = corpus.len();
    report.elapsed = start.elapsed();
    report
}
