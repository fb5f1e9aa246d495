//! The rules the diagnosis decides by, as data: what each says, in which stage it acts, why it
//! is so, and what measured it. `docs/diagnosis.md` lists the same table (a test checks that
//! every rule is there); the verdict's own rules are evaluated from
//! `pipeline::decide::VERDICT_RULES`, whose names are rows here.

use serde::Serialize;

/// One rule of the diagnosis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct DecisionRule {
    /// Its name (the verdict's rules are evaluated by this name).
    pub name: &'static str,
    /// The stage of the pipeline it acts in: `fit`, `observe`, `rank` or `decide`.
    pub stage: &'static str,
    /// What it says.
    pub rule: &'static str,
    /// Why it is so.
    pub why: &'static str,
    /// What measured it (the quality bench's tables, `cargo bench --bench diagnosis_quality`).
    pub measured: &'static str,
}

impl DecisionRule {
    /// The rule as a row of the table in `docs/diagnosis.md`: `| name | stage | rule | why |
    /// measured |`.
    pub fn markdown_row(&self) -> String {
        format!(
            "| `{}` | {} | {} | {} | {} |",
            self.name, self.stage, self.rule, self.why, self.measured
        )
    }
}

/// The header of the table of [`DECISION_RULES`] (two lines), as in `docs/diagnosis.md`.
pub const DECISION_RULES_HEADER: &str =
    "| rule | stage | what it says | why | what measured it |\n|---|---|---|---|---|";

/// Every rule the diagnosis decides by, in the order of the pipeline.
pub const DECISION_RULES: &[DecisionRule] = &[
    DecisionRule {
        name: "one_response_per_joint",
        stage: "fit",
        rule: "beside a tracking model in the user's forward model, no other tracking candidate",
        why: "a joint follows one response; two tracking models would compose",
        measured: "by construction; not measured on its own",
    },
    DecisionRule {
        name: "one_joint_offset",
        stage: "fit",
        rule: "each moving joint's offset alone is a form of joint_offset, with 2 ln m added to \
               its score for being the best of m joints",
        why: "one miscalibrated encoder is the common case, and fitted over all joints it pays \
              every joint's parameter penalty; without 2 ln m a one-joint offset, one parameter \
              that moves every landing a little, joins look-alike sets",
        measured: "an elbow offset named in 10/10 logs at 17 and 40 throws (was a finger slip); \
                   without 2 ln m the servo fell to 16/20 at 40 throws",
    },
    DecisionRule {
        name: "servo_fitted_second",
        stage: "fit",
        rule: "the servo is fitted in the second pass only (the lag stands in for it in the \
               first, which sets the noise)",
        why: "its response costs ten times a lag's",
        measured: "the speed bench (cargo bench --bench sim2real -- diagnosis): about 1 s per \
                   40-throw log with it",
    },
    DecisionRule {
        name: "servo_stands_in_for_a_lag",
        stage: "fit",
        rule: "when a servo at its highest damping fits within confounded_margin of the best \
               single, one joint's own lag beside the common one is tried, from the common \
               lag's optimum",
        why: "an overdamped servo is nearly a first-order lag: at its bound it stands in for \
              joints lagging unequally, which one time constant cannot follow",
        measured: "joints lagging unequally named 0/5 → 4/5 (17 throws), 3/5 (40); tried \
                   whenever any tracking model was close, it cost the preset servo 3 of 20 logs",
    },
    DecisionRule {
        name: "pairs_of_the_best",
        stage: "fit",
        rule: "pairs of the pairs_of_best best effects (one form each), never the servo, never \
               two tracking models, never more parameters than a quarter of the log's \
               coordinates",
        why: "the servo is the costliest fit and as flexible as a pair already; two tracking \
              models compose; a pair needs throws to be told from its parts",
        measured: "not measured on its own",
    },
    DecisionRule {
        name: "observations_contradict",
        stage: "observe",
        rule: "a model whose χ² of the observed release states, or of the flights from the \
               observed releases, is more than 3σ of that χ² above the best model's goes \
               (never every candidate)",
        why: "seen releases tell a slower release from drag, which landings alone cannot",
        measured: "with observations at 40 throws every catalogue effect named in 20/20 (drag \
                   1/20 when the after-release gap was only compared with its floor)",
    },
    DecisionRule {
        name: "traces_contradict",
        stage: "observe",
        rule: "a tracking model that explains the encoder traces worse than twice the best \
               one's RMS (plus 1e-4 rad), or no better than a model with fewer parameters \
               (within 10 %), goes; the others are refitted with the traces as a prior",
        why: "the traces measure a tracking model far better than landings do",
        measured: "with traces the servo's size within 20 % in 20/20 logs (9/18 when the \
                   traces only ruled models in or out)",
    },
    DecisionRule {
        name: "pair_margin",
        stage: "rank",
        rule: "a pair ranks above its better part only if it beats it by pair_margin (6)",
        why: "Occam beyond the parameter penalty: two effects that each move every landing a \
              little pair into anything",
        measured: "the servo 18 → 19 of 20 at 40 throws (a late hand paired with a ball offset \
                   was in its confounded set in 8 of 20 logs before)",
    },
    DecisionRule {
        name: "one_explanation",
        stage: "rank",
        rule: "a candidate that is a part or an extension of the best, or of a better rival, is \
               no rival; a pair whose parts are rivals adds none",
        why: "the same explanation at two resolutions is not another explanation",
        measured: "by construction; not measured on its own",
    },
    DecisionRule {
        name: "lag_or_servo",
        stage: "rank",
        rule: "a lag and a servo count as one tracking explanation beside another rival; when \
               they are the only two within the margin, both are named",
        why: "a lag is a servo's overdamped limit; from landings the log cannot tell them \
              apart, and encoder traces can",
        measured: "the servo 16 → 19 of 20 at 40 throws; the lag 16 → 20 at 17 throws",
    },
    DecisionRule {
        name: "noise_the_log_fits",
        stage: "decide",
        rule: "none when no candidate beats the user's model by none_margin, no structure is \
               left, and what the model leaves exceeds the configured noise: the verdict is \
               reached under the noise the log fits, and the report says how much more it \
               scatters",
        why: "more scatter than configured that nothing in the catalogue reduces and that does \
              not depend on where the throw went is noise (a hand or camera unlike the \
              configured one), not an effect",
        measured: "the physics robot's noise-only logs with 5 mm of configured landing noise \
                   (the ball's seat scatters it 1-2 cm more): none in 9 → 16 of 20 (blind \
                   seeds, 17 throws); paper_noise on the formula testbed 20/20 as before",
    },
    DecisionRule {
        name: "excess_over_floor",
        stage: "decide",
        rule: "unexplained when the judged model's χ² under the floor's noise is more than \
               excess_sigmas (4) standard deviations above what noise leaves (not when the \
               floor is the best model's own), unless the best explains explained_share (0.5) \
               or more of the held-out gap's size above the noise (then it is named, with what \
               it leaves)",
        why: "an effect outside the catalogue leaves more than noise; an effect whose form is \
              close to the catalogue's but not exact leaves a little more too, and is still \
              the effect",
        measured: "the physics robot (blind seeds, 17 throws) with the noise a user measured: \
                   effects named right 36 → 56 %, `none` on the noise 45 → 80 %, but confident \
                   wrong names 14 → 30 % and outside effects unexplained 52 → 20 %; out of the \
                   box 71 → 71 % right. The formula testbed's crosswind, 20/20 unexplained \
                   before, is named for the 68-100 % of its size a camera offset and a slip \
                   explain, leaving 11-36 σ, which the advice says",
    },
    DecisionRule {
        name: "excess_on_test_log",
        stage: "decide",
        rule: "unexplained when the judged model's χ² on the test log (each throw's counted up \
               to 16) is more than excess_sigmas above what noise and the fitted parameters' \
               own error give, unless the best explains explained_share of the gap",
        why: "a model that only fits where the training throws lie (a crosswind on flights all \
              alike looks like a camera's offset) does not carry over",
        measured: "the sway at 17 throws 16 → 20 of 20 unexplained; the UR5's crosswind wrongly \
                   named 5 → 2 of 10 (formula testbed, before the share)",
    },
    DecisionRule {
        name: "structure_left",
        stage: "decide",
        rule: "unexplained when a linear model of the throws' features beats the judged model's \
               leave-one-out χ² by more than structure_margin (12), unless the best explains \
               explained_share of the gap",
        why: "what the best leaves still depends on where the throw went",
        measured: "none on paper_noise in 20/20 (the rule does not invent structure)",
    },
    DecisionRule {
        name: "none_margin",
        stage: "decide",
        rule: "none when no candidate beats the user's model by more than none_margin (12)",
        why: "an effect must earn its place against the model the user has",
        measured: "paper_noise none in 20/20 at 17 and 40 throws, 10/10 on seeds 101-110",
    },
    DecisionRule {
        name: "confounded_margin",
        stage: "decide",
        rule: "confounded when another explanation scores within confounded_margin (4) of the \
               best, naming the observation that would separate them",
        why: "within the margin the log cannot tell them apart; saying so is better than a \
              confident wrong name",
        measured: "1 confident wrong name in 220 runs at 40 throws",
    },
    DecisionRule {
        name: "identified",
        stage: "decide",
        rule: "identified otherwise: the best explains the log down to the noise floor, or \
               the greater part of its gap (the verdict says what it leaves), and nothing \
               rivals it",
        why: "what is left",
        measured: "the true effect named in 19-20 of 20 runs at 40 throws on the formula testbed; \
                   on the physics robot (blind seeds, 17 throws) 71 % of the effects out of the \
                   box, 56 % with the noise measured (crates/sim2real/README.md)",
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnosis::pipeline::VERDICT_RULES;

    #[test]
    fn every_verdict_rule_is_listed_in_decide() {
        for v in VERDICT_RULES {
            let row = DECISION_RULES.iter().find(|r| r.name == v.name);
            assert_eq!(row.map(|r| r.stage), Some("decide"), "{}", v.name);
        }
        let names: Vec<&str> = DECISION_RULES.iter().map(|r| r.name).collect();
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), names.len(), "rule names repeat");
    }
}
