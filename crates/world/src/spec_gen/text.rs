//! The spelling of the generated formulas: primed names, "keeps its
//! value", "changes", and the one-hot lines.

use super::Line;

pub(super) fn primed(p: &str, next: bool) -> String {
    if next {
        format!("{p}'")
    } else {
        p.to_string()
    }
}

/// `((a <-> a') & (b <-> b'))`: every proposition keeps its value.
pub(super) fn stay(props: &[String]) -> String {
    let parts: Vec<String> = props.iter().map(|p| format!("({p} <-> {p}')")).collect();
    format!("({})", parts.join(" & "))
}

/// `((a <-> !a') | ...)`: some proposition changes.
pub(super) fn changed(props: &[String]) -> String {
    let parts: Vec<String> = props.iter().map(|p| format!("({p} <-> !{p}')")).collect();
    format!("({})", parts.join(" | "))
}

/// At most one of `ps` holds, in `n - 1` lines of `n log n` literals in
/// all: `!((a | b) & (c | d | e))`, the first half against the second,
/// then each half alike. The lines the solver's group detection reads
/// (mend-synth `one_hot.rs`) have exactly this form.
///
/// Why the compact spelling means what env_repair's does: two places of
/// one object hold together exactly when some line here has one of them
/// on each side, so these lines and the pairwise `!(a & b)` lines allow
/// the same valuations; with the at-least-one line, every valuation they
/// allow puts the object in exactly one place, and there a location state
/// `p_i` equals `p_i & !p_j & ...` ([`super::Gen::state`]). The lines stand in
/// `[ENV_TRANS_HARD]` unprimed and primed, so in the game every
/// transition the environment may take satisfies them at both ends
/// (`[ENV_INIT]` is one-hot too), and every other formula has the same
/// meaning there in either spelling; `[CHANGE_CONS]` repeats them for
/// repair. The monitor judges a reading line by line: a reading with an
/// object in two places (or none) violates one of these lines (or the
/// at-least-one line) in either spelling, so it is reported as a
/// violated assumption either way.
pub(super) fn exclusion_lines(ps: &[String], out: &mut Vec<Line>) {
    if ps.len() < 2 {
        return;
    }
    let (left, right) = ps.split_at(ps.len() / 2);
    out.push(Line::Formula(format!("!({} & {})", any_of(left), any_of(right))));
    exclusion_lines(left, out);
    exclusion_lines(right, out);
}

/// `a`, or `(a | b | ...)`.
fn any_of(ps: &[String]) -> String {
    match ps {
        [one] => one.clone(),
        _ => format!("({})", ps.join(" | ")),
    }
}

/// Exactly one of the names, or none (`(a & !b) | (!a & b) | (!a & !b)`).
pub(super) fn at_most_one(names: &[String], next: bool) -> String {
    let mut terms = Vec::with_capacity(names.len() + 1);
    for k in 0..=names.len() {
        let lits: Vec<String> = names
            .iter()
            .enumerate()
            .map(|(i, n)| if i == k { primed(n, next) } else { format!("!{}", primed(n, next)) })
            .collect();
        terms.push(format!("({})", lits.join(" & ")));
    }
    terms.join(" | ")
}
