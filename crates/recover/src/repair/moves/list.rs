//! The feasible-transitions list: its lines read with their positions, and
//! its names checked against the spec, so a typo is an error at its line
//! and column instead of a move that is silently never made.

use super::Move;
use mend_logic::{Spec, Symbol, VarId, VarKind};

/// A line of a feasible-transitions list that is not a move, or that names
/// something the spec does not have.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("line {line}, column {column}: {message}")]
pub struct MovesError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
    /// Byte offset of the offending text in the list.
    pub offset: usize,
    /// Its length in bytes.
    pub len: usize,
    /// What is wrong and what was expected.
    pub message: String,
}

/// A name as written, with its byte offset in the list.
pub(super) struct Name<'t> {
    text: &'t str,
    at: usize,
    /// `(object, its offset)` when written as a place in `object: from -> to`.
    object: Option<(&'t str, usize)>,
    /// Whether the move changes it (else it is a guard).
    changed: bool,
}

/// Every move of the list, each with the names it was written with.
pub(super) fn parse(text: &str) -> Result<Vec<(Move, Vec<Name<'_>>)>, MovesError> {
    let mut out = Vec::new();
    let mut start = 0;
    for raw in text.split_inclusive('\n') {
        let line_at = start;
        start += raw.len();
        let (line, at) = trimmed(raw, line_at);
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut m = Move::default();
        let mut names = Vec::new();
        let mut part_at = at;
        for part in line.split(", ") {
            let (one, mut written) = parse_part(text, part, part_at)?;
            m.guard.extend(one.guard);
            m.from.extend(one.from);
            m.to.extend(one.to);
            names.append(&mut written);
            part_at += part.len() + 2;
        }
        out.push((m, names));
    }
    Ok(out)
}

/// One `object: from -> to` or `a & b -> c & b` at byte offset `at`.
fn parse_part<'t>(text: &'t str, part: &'t str, at: usize) -> Result<(Move, Vec<Name<'t>>), MovesError> {
    let (object, change, change_at) = match part.find(':') {
        Some(i) => {
            let (o, o_at) = trimmed(&part[..i], at);
            if !is_name(o) {
                return Err(error(
                    text,
                    o_at,
                    o.len(),
                    format!("`{o}` is not an object name: expected `object: from -> to`"),
                ));
            }
            (Some((o, o_at)), &part[i + 1..], at + i + 1)
        }
        None => (None, part, at),
    };
    let (before, after) = arrow(text, change, change_at)?;
    let (a, b) = (names(text, before)?, names(text, after)?);
    match object {
        Some((o, o_at)) => {
            let ([from], [to]) = (a.as_slice(), b.as_slice()) else {
                let (c, c_at) = trimmed(change, change_at);
                let msg = format!("`{c}`: `{o}: from -> to` moves the object from one place to one other place");
                return Err(error(text, c_at, c.len(), msg));
            };
            let names = [from, to].map(|&(n, n_at)| Name { text: n, at: n_at, object: Some((o, o_at)), changed: true });
            Ok((Move::one_hot(o, from.0, to.0, Vec::new()), names.into_iter().collect()))
        }
        None => {
            let (a_names, b_names): (Vec<&str>, Vec<&str>) =
                (a.iter().map(|n| n.0).collect(), b.iter().map(|n| n.0).collect());
            let m = Move::plain(&a_names, &b_names);
            let names = a
                .iter()
                .chain(&b)
                .map(|&(n, n_at)| Name {
                    text: n,
                    at: n_at,
                    object: None,
                    changed: !(a_names.contains(&n) && b_names.contains(&n)),
                })
                .collect();
            Ok((m, names))
        }
    }
}

/// Text of the list and its byte offset.
type Piece<'t> = (&'t str, usize);

/// The two sides of the one `->` in `change` (at byte offset `at`), each
/// with its offset.
fn arrow<'t>(text: &str, change: &'t str, at: usize) -> Result<(Piece<'t>, Piece<'t>), MovesError> {
    let mut arrows = change.match_indices("->");
    match (arrows.next(), arrows.next()) {
        (Some((i, _)), None) => Ok(((&change[..i], at), (&change[i + 2..], at + i + 2))),
        (Some(_), Some((j, _))) => Err(error(
            text,
            at + j,
            2,
            "a second `->`: a line is one step (write a longer way as one line per step)".into(),
        )),
        (None, _) => {
            let wrong = ["=>", "→", "<-", "-", ">", "="].iter().find_map(|w| change.find(w).map(|i| (i, *w)));
            Err(match wrong {
                Some((i, w)) => error(text, at + i, w.len(), format!("`{w}` is not the arrow: expected `from -> to`")),
                None => {
                    let (c, c_at) = trimmed(change, at);
                    error(text, c_at, c.len(), format!("`{c}` is not a move: expected `object: from -> to`"))
                }
            })
        }
    }
}

/// The `&`-joined names of one side of a move (`-` or nothing: none).
fn names<'t>(text: &str, (side, at): Piece<'t>) -> Result<Vec<Piece<'t>>, MovesError> {
    let (s, s_at) = trimmed(side, at);
    if s.is_empty() || s == "-" {
        return Ok(Vec::new());
    }
    let mut out = Vec::new();
    let mut piece_at = s_at;
    for piece in s.split('&') {
        let (n, n_at) = trimmed(piece, piece_at);
        piece_at += piece.len() + 1;
        if !is_name(n) {
            let shown = if n.is_empty() { "nothing".to_string() } else { format!("`{n}`") };
            return Err(error(text, n_at, n.len(), format!("{shown} is not a name: expected a place or an input")));
        }
        out.push((n, n_at));
    }
    Ok(out)
}

/// Names as specs spell their variables.
fn is_name(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_alphanumeric() || matches!(c, '_' | '.' | '@' | '[' | ']' | '\''))
}

/// `s` (at byte offset `at`) without surrounding white space, and where it starts.
fn trimmed(s: &str, at: usize) -> (&str, usize) {
    let t = s.trim_start();
    let lead = s.len() - t.len();
    (t.trim_end(), at + lead)
}

fn error(text: &str, at: usize, len: usize, message: String) -> MovesError {
    let before = &text[..at];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    MovesError {
        line: before.matches('\n').count() + 1,
        column: before[line_start..].chars().count() + 1,
        offset: at,
        len,
        message,
    }
}

/// Most names an error lists.
const LISTED: usize = 12;

/// A name is a Boolean input of `spec` (and controllable when the move
/// changes it and the spec says which inputs are).
pub(super) fn check_name(
    text: &str,
    spec: &Spec,
    controllable: Option<&[VarId]>,
    n: &Name<'_>,
) -> Result<(), MovesError> {
    let var = match n.object {
        Some((o, _)) => format!("p_{o}_{}", n.text),
        None => n.text.to_string(),
    };
    let input = match spec.vars.lookup(&var) {
        Some(Symbol::Bool(v)) if spec.vars.kind(v) == VarKind::Input => v,
        _ => return Err(unknown(text, spec, n, &var)),
    };
    if n.changed && controllable.is_some_and(|c| !c.contains(&input)) {
        let msg = format!("`{var}` is not controllable: a new skill cannot change it");
        return Err(error(text, n.at, n.text.len(), msg));
    }
    Ok(())
}

/// Why `var` (written as `n`) is not an input: an unknown object, an
/// unknown place of a known object, or an unknown input.
fn unknown(text: &str, spec: &Spec, n: &Name<'_>, var: &str) -> MovesError {
    let inputs: Vec<&str> = spec.vars.of_kind(VarKind::Input).into_iter().map(|v| spec.vars.name(v)).collect();
    let Some((o, o_at)) = n.object else {
        return error(text, n.at, n.text.len(), format!("`{var}` is not an input of the spec"));
    };
    let prefix = format!("p_{o}_");
    let places: Vec<&str> = inputs.iter().filter_map(|i| i.strip_prefix(prefix.as_str())).collect();
    if places.is_empty() {
        let msg = format!("no object `{o}` in the spec (no input `{prefix}...`)");
        return error(text, o_at, o.len(), msg);
    }
    let more = if places.len() > LISTED { ", ..." } else { "" };
    let shown = places[..places.len().min(LISTED)].join(", ");
    error(
        text,
        n.at,
        n.text.len(),
        format!("object `{o}` has no place `{}` in the spec (its places: {shown}{more})", n.text),
    )
}

#[cfg(test)]
mod tests {
    use super::super::AllowedMoves;

    fn spec() -> mend_logic::Spec {
        // The frame axiom makes the base's places controllable, not the cone's.
        let text = "[INPUT]\np_base_x1\np_base_x2\np_cone_x1\np_cone_x2\ny1\n\n[OUTPUT]\ngo\n\n\
                    [ENV_TRANS_HARD]\n!go -> ((p_base_x1 <-> p_base_x1') & (p_base_x2 <-> p_base_x2'))\n";
        mend_logic::parse_str("s.structuredslugsplus", text, mend_logic::Format::StructuredSlugsPlus).expect("parses")
    }

    fn err(text: &str) -> String {
        AllowedMoves::parse_for(text, &spec()).expect_err("a bad line").to_string()
    }

    #[test]
    fn a_wrong_arrow_is_pointed_at() {
        assert_eq!(
            err("base: x1 -> x2\n  base: x1 => x2\n"),
            "line 2, column 12: `=>` is not the arrow: expected `from -> to`"
        );
        assert_eq!(
            err("base: x1 -> x2 -> x1"),
            "line 1, column 16: a second `->`: a line is one step (write a longer way as one line per step)"
        );
        assert_eq!(err("base x1 x2"), "line 1, column 1: `base x1 x2` is not a move: expected `object: from -> to`");
        assert_eq!(err("base: x1 -> x2 x1"), "line 1, column 13: `x2 x1` is not a name: expected a place or an input");
        assert_eq!(
            err("base: x1 & x2 -> x1"),
            "line 1, column 7: `x1 & x2 -> x1`: `base: from -> to` moves the object from one place to one other place"
        );
    }

    #[test]
    fn unknown_objects_places_and_inputs_are_errors() {
        assert_eq!(err("# ok\nbse: x1 -> x2"), "line 2, column 1: no object `bse` in the spec (no input `p_bse_...`)");
        assert_eq!(
            err("base: x1 -> x2, base: x2 -> x9"),
            "line 1, column 29: object `base` has no place `x9` in the spec (its places: x1, x2)"
        );
        assert_eq!(err("x0 & y1 -> y1"), "line 1, column 1: `x0` is not an input of the spec");
        assert_eq!(err("go -> -"), "line 1, column 1: `go` is not an input of the spec");
    }

    #[test]
    fn a_move_of_what_no_skill_controls_is_an_error() {
        assert_eq!(
            err("cone: x1 -> x2"),
            "line 1, column 7: `p_cone_x1` is not controllable: a new skill cannot change it"
        );
        // A guard may be anything.
        let moves = AllowedMoves::parse_for("p_base_x1 & y1 -> p_base_x2 & y1", &spec()).expect("valid");
        assert_eq!(moves.moves[0].guard, vec![("y1".to_string(), true)]);
    }
}
