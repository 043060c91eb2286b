//! What-if forks: the recorded mission again with one more operator message at a chosen
//! step, and where the two event logs first part.

use serde::{Deserialize, Serialize};

use crate::mission::{Event, OperatorInput, Outcome};

/// One more operator message, after step `after_step` of a recorded mission. The recorded
/// inputs are all kept (those after the fork point too: the operator's script, played into
/// the new branch).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ForkPlan {
    /// The fork point, in steps.
    pub after_step: u64,
    /// What the operator says there.
    pub text: String,
}

/// The inputs of the fork: the recorded ones, with the plan's message after those that
/// arrived at or before its step.
pub fn fork_inputs(recorded: &[OperatorInput], plan: &ForkPlan) -> Vec<OperatorInput> {
    let split = recorded.partition_point(|i| i.after_step <= plan.after_step);
    let mut inputs = recorded[..split].to_vec();
    inputs.push(OperatorInput {
        after_step: plan.after_step,
        text: plan.text.clone(),
    });
    inputs.extend_from_slice(&recorded[split..]);
    inputs
}

/// One branch of a fork, run to its end.
#[derive(Clone, Debug, PartialEq)]
pub struct Branch {
    /// Its inputs.
    pub inputs: Vec<OperatorInput>,
    /// Its events.
    pub events: Vec<Event>,
    /// How it ended.
    pub outcome: Outcome,
}

/// Where two event logs first differ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Divergence {
    /// The index of the first event that differs (or that one log lacks).
    pub index: usize,
    /// Its sim time, seconds (the earlier of the two where both have one).
    pub t_s: f32,
}

/// The first point where `a` and `b` differ; `None` when they are the same log.
pub fn first_divergence(a: &[Event], b: &[Event]) -> Option<Divergence> {
    let index = a
        .iter()
        .zip(b)
        .position(|(x, y)| x != y)
        .or_else(|| (a.len() != b.len()).then_some(a.len().min(b.len())))?;
    let t_s = match (a.get(index), b.get(index)) {
        (Some(x), Some(y)) => x.t_s().min(y.t_s()),
        (Some(x), None) | (None, Some(x)) => x.t_s(),
        (None, None) => 0.0,
    };
    Some(Divergence { index, t_s })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(after_step: u64, text: &str) -> OperatorInput {
        OperatorInput {
            after_step,
            text: text.into(),
        }
    }

    #[test]
    fn the_fork_message_comes_after_inputs_at_its_step() {
        let recorded = [input(10, "a"), input(20, "b"), input(30, "c")];
        let plan = ForkPlan {
            after_step: 20,
            text: "x".into(),
        };
        let texts: Vec<String> = fork_inputs(&recorded, &plan)
            .into_iter()
            .map(|i| i.text)
            .collect();
        assert_eq!(texts, ["a", "b", "x", "c"]);
    }

    #[test]
    fn divergence_names_the_first_difference_or_a_missing_tail() {
        let e = |t_s: f32, success: bool| Event::Outcome { t_s, success };
        let a = [e(1.0, true), e(2.0, true)];
        assert_eq!(first_divergence(&a, &a), None);
        let b = [e(1.0, true), e(3.0, true)];
        assert_eq!(
            first_divergence(&a, &b),
            Some(Divergence { index: 1, t_s: 2.0 })
        );
        assert_eq!(
            first_divergence(&a, &a[..1]),
            Some(Divergence { index: 1, t_s: 2.0 })
        );
    }
}
