//! Small scenarios (in mend's TOML format) shared by the unit tests of
//! mend-world and mend-sim, so that the tests of grounding, skills, actions,
//! the scene, the script and the simulator agree on one world.
//!
//! Each constant is a world: its `[regions]` and `[objects]` tables. A test
//! appends what it is about (`[skills]`, `[task]`, `[inputs]`,
//! `[simulator]`, `[[disturbances]]`) with `format!`. [`CORRIDOR`] is the
//! shared world; the others are variants for tests that need a different
//! one, each saying why.

/// The corridor's regions: three 1 m floor rooms in a row along x,
/// `a | b | c` (x from 0 to 3, y from 0 to 1), and a shelf behind `a`
/// (y from 1 to 2, 0.5 m to 0.8 m high) the arm reaches from `a` and `b`.
macro_rules! corridor_regions {
    () => {
        r#"[regions]
a = { type = "floor", box = [[0.0, 1.0], [0.0, 1.0]] }
b = { type = "floor", box = [[1.0, 2.0], [0.0, 1.0]] }
c = { type = "floor", box = [[2.0, 3.0], [0.0, 1.0]] }
shelf = { type = "table", box = [[0.0, 1.0], [1.0, 2.0], [0.5, 0.8]], reach = ["a", "b"] }
"#
    };
}

/// The desk behind `c`, as high as the shelf, reached from `b` and `c`.
macro_rules! desk {
    () => {
        r#"desk = { type = "table", box = [[2.0, 3.0], [1.0, 2.0], [0.5, 0.8]], reach = ["b", "c"] }
"#
    };
}

/// The corridor's objects: the robot base in `a` and a cup on the shelf.
macro_rules! corridor_objects {
    () => {
        r#"[objects]
base = { category = "controllable", type = "mobile", at = "a" }
cup = { category = "controllable", type = "manipulation", at = "shelf" }
"#
    };
}

/// Only the `[regions]` table of [`CORRIDOR`], for a test that places other
/// objects in the same rooms (an obstacle, a cup already in the gripper).
pub const CORRIDOR_REGIONS: &str = corridor_regions!();

/// The shared small workspace: the rooms `a | b | c` in a row, a shelf
/// behind `a` reached from `a` and `b`, the robot base in `a` and a cup on
/// the shelf. The cup's locations are `shelf` and `ee`.
pub const CORRIDOR: &str = concat!(corridor_regions!(), corridor_objects!());

/// [`CORRIDOR`] with a desk behind `c` (reached from `b` and `c`, not from
/// `a`), for tests that place the cup somewhere else. A variant rather
/// than the shared world because the desk is a location of the cup: the
/// skills' states would all gain `p_cup_desk`.
pub const CORRIDOR_WITH_DESK: &str = concat!(corridor_regions!(), desk!(), corridor_objects!());

/// Four 1 m rooms around a corner, `d c` above `a b` (so `a` and `c` meet
/// only at a corner), the base in `a` and an uncontrollable cone in `c`:
/// for feasibility checks, which need a diagonal neighbour and an obstacle.
pub const FOUR_ROOMS: &str = r#"[regions]
a = { type = "floor", box = [[0.0, 1.0], [0.0, 1.0]] }
b = { type = "floor", box = [[1.0, 2.0], [0.0, 1.0]] }
c = { type = "floor", box = [[1.0, 2.0], [1.0, 2.0]] }
d = { type = "floor", box = [[0.0, 1.0], [1.0, 2.0]] }
[objects]
base = { category = "controllable", type = "mobile", at = "a" }
cone = { category = "uncontrollable", type = "mobile", at = "c" }
"#;

/// Two rooms `a | b` and a shelf right above `a` (same footprint, 1 m to
/// 1.5 m high) with a box on it: for inverse grounding, where a pose can be
/// on the shelf and near the end effector at once.
pub const SHELF_ABOVE_THE_FLOOR: &str = r#"[regions]
a = { type = "floor", box = [[0.0, 1.0], [0.0, 1.0]] }
b = { type = "floor", box = [[1.0, 2.0], [0.0, 1.0]] }
shelf = { type = "table", box = [[0.0, 1.0], [0.0, 1.0], [1.0, 1.5]], reach = ["a"] }
[objects]
base = { category = "controllable", type = "mobile", at = "a" }
box = { category = "controllable", type = "manipulation", at = "shelf" }
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_corridor_worlds_share_their_rooms() {
        assert!(CORRIDOR.starts_with(CORRIDOR_REGIONS));
        assert!(CORRIDOR_WITH_DESK.starts_with(CORRIDOR_REGIONS));
        assert!(CORRIDOR_WITH_DESK.contains("desk = ") && !CORRIDOR.contains("desk"));
        assert!(CORRIDOR.ends_with(&CORRIDOR_WITH_DESK[CORRIDOR_WITH_DESK.find("[objects]").unwrap()..]));
    }
}
