//! Generated workspaces for scale tests and benchmarks: grids of 1 m floor
//! cells (a one-row grid is a corridor) with a robot shuttling along row 0,
//! static obstacles parked off the route, objects carried between tables at
//! the two ends of the route, and a disturbance script that moves an
//! obstacle onto the route in use, again and again.
//!
//! The result is scenario TOML, the format a user writes, so that a
//! generated workspace can be read, edited and run like any other.

use crate::error::{ErrorKind, WorldError};
use std::fmt::Write as _;

/// The shape of a generated workspace.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GridWorkspace {
    /// Cells along x (the route is row 0, from `c0_0` to the last cell).
    pub width: usize,
    /// Rows of cells along y; 1 makes a corridor.
    pub height: usize,
    /// Static obstacles. In a grid they are parked in the top row; in a
    /// corridor each has a side room (a bay cell below the corridor).
    pub obstacles: usize,
    /// Objects the robot carries back and forth between a table at each end
    /// of the route (tables below row 0, reached from the cell above them).
    pub carried: usize,
    /// Disturbances, each moving the next obstacle onto the route while the
    /// robot sets off along it (at most one per obstacle).
    pub blockages: usize,
    /// A table standing inside the grid: the cells it covers are no floor,
    /// so the robot drives around it (a hole in the open grid). Off row 0,
    /// the route, and off the top row when obstacles park there.
    pub table_hole: Option<Hole>,
    /// A corridor's side room: a second row of cells above corridor cells
    /// `from..=to`, open to the corridor along its whole length, so that a
    /// blockage between `from` and `to` has a detour through it.
    pub side_room: Option<SideRoom>,
}

/// Cells `x..x + width` by `y..y + height` of a grid, covered by a table
/// (`tmid`) that the robot reaches from the floor cells around it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hole {
    /// First covered column.
    pub x: usize,
    /// First covered row.
    pub y: usize,
    /// Covered columns.
    pub width: usize,
    /// Covered rows.
    pub height: usize,
}

impl Hole {
    fn covers(&self, x: usize, y: usize) -> bool {
        (self.x..self.x + self.width).contains(&x) && (self.y..self.y + self.height).contains(&y)
    }
}

/// Side-room cells `s<x>` above corridor cells `from..=to`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SideRoom {
    /// The first corridor cell the room runs along.
    pub from: usize,
    /// The last one.
    pub to: usize,
}

impl GridWorkspace {
    /// A `width` x `height` grid with nothing but the robot.
    pub fn grid(width: usize, height: usize) -> Self {
        GridWorkspace { width, height, obstacles: 0, carried: 0, blockages: 0, table_hole: None, side_room: None }
    }

    /// A `width` x `height` grid (at least 3 x 3) with a table covering its
    /// middle cells: every cell but those of row 0 and the outer ring, so a
    /// 4 x 4 grid has a 2 x 2 table with twelve floor cells around it. One
    /// obstacle and one blockage of the route: the detour goes around the
    /// table.
    pub fn with_table_in_middle(width: usize, height: usize) -> Self {
        let hole = Hole { x: 1, y: 1, width: width.saturating_sub(2), height: height.saturating_sub(2) };
        GridWorkspace { obstacles: 1, blockages: 1, table_hole: Some(hole), ..Self::grid(width, height) }
    }

    /// A corridor of `width` cells with a side room above its inside cells
    /// (`1..=width - 2`), one obstacle in a bay and one blockage of the
    /// corridor: the detour runs through the side room.
    pub fn corridor_with_side_room(width: usize) -> Self {
        let room = SideRoom { from: 1, to: width.saturating_sub(2) };
        GridWorkspace { obstacles: 1, blockages: 1, side_room: Some(room), ..Self::grid(width, 1) }
    }

    /// Floor regions: the cells (less the table's), the side room's and,
    /// in a corridor, the obstacles' bays.
    pub fn floor_regions(&self) -> usize {
        let hole = self.table_hole.map_or(0, |h| h.width * h.height);
        let room = self.side_room.map_or(0, |r| r.to + 1 - r.from);
        self.width * self.height - hole + room + if self.height == 1 { self.obstacles } else { 0 }
    }

    /// The scenario's name, e.g. `grid10x10_o3_c1_b3` (with `_t<x>_<y>_<w>x<h>`
    /// for a table in the grid, `_s<from>_<to>` for a side room).
    pub fn name(&self) -> String {
        let mut name =
            format!("grid{}x{}_o{}_c{}_b{}", self.width, self.height, self.obstacles, self.carried, self.blockages);
        if let Some(h) = self.table_hole {
            let _ = write!(name, "_t{}_{}_{}x{}", h.x, h.y, h.width, h.height);
        }
        if let Some(r) = self.side_room {
            let _ = write!(name, "_s{}_{}", r.from, r.to);
        }
        name
    }

    fn is_floor(&self, x: usize, y: usize) -> bool {
        !self.table_hole.is_some_and(|h| h.covers(x, y))
    }

    fn check(&self) -> Result<(), WorldError> {
        let fail = |m: String| Err(WorldError::new(ErrorKind::Invalid, m));
        if self.width < 2 || self.height < 1 {
            return fail(format!("a grid needs at least 2 x 1 cells, not {} x {}", self.width, self.height));
        }
        if self.blockages > self.obstacles {
            return fail(format!("{} blockages need as many obstacles, not {}", self.blockages, self.obstacles));
        }
        if self.height > 1 && self.obstacles > self.width {
            return fail(format!("{} obstacles do not fit in the top row of {} cells", self.obstacles, self.width));
        }
        // Each end of the route has one table per carried object, one per
        // cell, and the two ends must not share a cell.
        if 2 * self.carried > self.width {
            return fail(format!("{} carried objects need a route of {} cells", self.carried, 2 * self.carried));
        }
        if self.height == 1 && self.obstacles > self.width.saturating_sub(2 * self.carried) {
            return fail(format!("{} obstacle bays do not fit between the corridor's tables", self.obstacles));
        }
        if let Some(h) = self.table_hole {
            let top = if self.obstacles > 0 { self.height - 1 } else { self.height };
            if h.width == 0 || h.height == 0 || h.y == 0 || h.x + h.width > self.width || h.y + h.height > top {
                return fail(format!(
                    "a table over cells {}..{} x {}..{} does not fit a {} x {} grid off row 0 (the route){}",
                    h.x,
                    h.x + h.width,
                    h.y,
                    h.y + h.height,
                    self.width,
                    self.height,
                    if self.obstacles > 0 { " and the top row (the obstacles')" } else { "" }
                ));
            }
        }
        if let Some(r) = self.side_room {
            if self.height != 1 || r.from >= r.to || r.to >= self.width {
                return fail(format!(
                    "a side room along cells {}..={} needs a corridor (height 1) longer than {} cells, from < to",
                    r.from, r.to, r.to
                ));
            }
        }
        Ok(())
    }

    /// The scenario as TOML.
    pub fn to_toml(&self) -> Result<String, WorldError> {
        self.check()?;
        let mut t = String::new();
        let _ = writeln!(t, "# Generated by mend: {}", self.describe());
        let _ = writeln!(t, "[scenario]\nname = \"{}\"\n\n[regions]", self.name());
        self.write_regions(&mut t);
        self.write_objects(&mut t);
        self.write_skills(&mut t);
        self.write_task(&mut t);
        let _ = writeln!(t, "\n[repair]\nmobile_repair = true\nswitch_repair = true");
        let _ = writeln!(
            t,
            "\n[simulator]\ndt = 0.1\nbase_speed = 1.0\narm_duration = 1.0\nmax_time = {}.0",
            self.max_time()
        );
        if self.carried > 0 {
            // The gripper at table height: a held object's pose is the base's
            // plus this offset, and the tables' boxes have a height axis, so
            // without it a carried object would have no height to ground by.
            let _ = writeln!(t, "ee_offset = [0.0, 0.0, 0.8]");
        }
        self.write_disturbances(&mut t);
        Ok(t)
    }

    fn describe(&self) -> String {
        format!(
            "{} x {} cells, {} static obstacle(s), {} carried object(s), {} blockage(s) of the route",
            self.width, self.height, self.obstacles, self.carried, self.blockages
        )
    }

    fn max_time(&self) -> usize {
        // Ten trips along the route, and the arm's time at both ends.
        (self.width * 10 + self.carried * 40).max(60)
    }

    /// x of the tables at the start (`left`) or the end of the route.
    fn table_x(&self, i: usize, left: bool) -> usize {
        if left {
            i
        } else {
            self.width - 1 - i
        }
    }

    /// x of obstacle `i`'s parking place and of the route cell it blocks.
    fn obstacle_x(&self, i: usize) -> usize {
        if self.height == 1 {
            // Bays between the two ends' tables.
            self.carried + i
        } else {
            (i * self.width) / self.obstacles.max(1)
        }
    }

    fn blocked_x(&self, i: usize) -> usize {
        // Spread over the inside of the route, never its two ends.
        let inner = self.width.saturating_sub(2).max(1);
        1 + ((i + 1) * inner) / (self.blockages + 1)
    }

    fn write_regions(&self, t: &mut String) {
        for y in 0..self.height {
            for x in (0..self.width).filter(|&x| self.is_floor(x, y)) {
                let _ = writeln!(t, "c{x}_{y} = {{ type = \"floor\", box = {} }}", cell_box(x as f64, y as f64));
            }
        }
        if let Some(h) = self.table_hole {
            self.write_hole(t, h);
        }
        if let Some(r) = self.side_room {
            for x in r.from..=r.to {
                let _ = writeln!(t, "s{x} = {{ type = \"floor\", box = {} }}", cell_box(x as f64, 1.0));
            }
        }
        if self.height == 1 {
            for i in 0..self.obstacles {
                let x = self.obstacle_x(i);
                let _ = writeln!(t, "bay{i} = {{ type = \"floor\", box = {} }}", cell_box(x as f64, -1.0));
            }
        }
        for i in 0..self.carried {
            for (left, side) in [(true, "l"), (false, "r")] {
                let x = self.table_x(i, left);
                // Tables stand below row 0, clear of the bays, 0.7 m high.
                let _ = writeln!(
                    t,
                    "t{side}{i} = {{ type = \"table\", box = [[{x}.0, {}.0], [-1.0, -0.5], [0.7, 0.9]], reach = [\"c{x}_0\"] }}",
                    x + 1
                );
            }
        }
    }

    /// The table over the hole, reached from every floor cell beside it.
    fn write_hole(&self, t: &mut String, h: Hole) {
        let mut reach = Vec::new();
        for y in h.y.saturating_sub(1)..(h.y + h.height + 1).min(self.height) {
            for x in h.x.saturating_sub(1)..(h.x + h.width + 1).min(self.width) {
                let beside = (h.x..h.x + h.width).contains(&x) != (h.y..h.y + h.height).contains(&y);
                if beside && self.is_floor(x, y) {
                    reach.push(format!("\"c{x}_{y}\""));
                }
            }
        }
        let _ = writeln!(
            t,
            "tmid = {{ type = \"table\", box = [[{}.0, {}.0], [{}.0, {}.0], [0.7, 0.9]], reach = [{}] }}",
            h.x,
            h.x + h.width,
            h.y,
            h.y + h.height,
            reach.join(", ")
        );
    }

    fn write_objects(&self, t: &mut String) {
        let _ = writeln!(t, "\n[objects]\nrobot = {{ category = \"controllable\", type = \"mobile\", at = \"c0_0\" }}");
        for i in 0..self.obstacles {
            let at = if self.height == 1 {
                format!("bay{i}")
            } else {
                format!("c{}_{}", self.obstacle_x(i), self.height - 1)
            };
            let _ = writeln!(t, "cone{i} = {{ category = \"uncontrollable\", type = \"mobile\", at = \"{at}\" }}");
        }
        for i in 0..self.carried {
            let _ = writeln!(t, "box{i} = {{ category = \"controllable\", type = \"manipulation\", at = \"tl{i}\" }}");
        }
    }

    /// Route cells where the robot stops: both ends and every table's cell.
    fn stations(&self) -> Vec<usize> {
        let mut xs: Vec<usize> =
            (0..self.carried).flat_map(|i| [self.table_x(i, true), self.table_x(i, false)]).collect();
        xs.extend([0, self.width - 1]);
        xs.sort();
        xs.dedup();
        xs
    }

    fn write_skills(&self, t: &mut String) {
        let _ = writeln!(t, "\n[skills]");
        let route = |from: usize, to: usize| -> String {
            let xs: Vec<usize> = if from < to { (from..=to).collect() } else { (to..=from).rev().collect() };
            xs.iter().map(|x| format!("c{x}_0")).collect::<Vec<_>>().join(" -> ")
        };
        for pair in self.stations().windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let _ = writeln!(t, "go_{a}_{b} = \"{}\"", route(a, b));
            let _ = writeln!(t, "go_{b}_{a} = \"{}\"", route(b, a));
        }
        for i in 0..self.carried {
            for side in ["l", "r"] {
                let _ = writeln!(t, "pick{side}{i} = \"pick box{i} from t{side}{i}\"");
                let _ = writeln!(t, "place{side}{i} = \"place box{i} on t{side}{i}\"");
            }
        }
    }

    fn write_task(&self, t: &mut String) {
        let goals: Vec<String> = if self.carried == 0 {
            vec![format!("p_robot_c{}_0", self.width - 1), "p_robot_c0_0".into()]
        } else {
            (0..self.carried).flat_map(|i| [format!("p_box{i}_tr{i}"), format!("p_box{i}_tl{i}")]).collect()
        };
        let quoted: Vec<String> = goals.iter().map(|g| format!("\"{g}\"")).collect();
        let _ = writeln!(t, "\n[task]\ngoals = [{}]\none_object_per_region = true", quoted.join(", "));
        let statics: Vec<String> = (0..self.obstacles).map(|i| format!("\"cone{i}\"")).collect();
        let _ = writeln!(t, "static = [{}]", statics.join(", "));
    }

    /// Blockage `i` happens as the robot leaves an end of the route for the
    /// `(i / 2 + 1)`-th time, alternating ends: the route in use is blocked
    /// on the way out, then on the way back, and so on. The trigger names
    /// no skill, since a repair replaces the routes with new skills: the
    /// robot stands at the end (with the first box in its gripper, when it
    /// carries one), and the cone moves a moment later, as it drives off.
    fn write_disturbances(&self, t: &mut String) {
        let stations = self.stations();
        let (first, last) = (stations[0], stations[stations.len() - 1]);
        for i in 0..self.blockages {
            let end = if i % 2 == 0 { first } else { last };
            // Holding the box at an end starts on arriving there too: at
            // the far end a leave is every second time (2, 4, ...), at the
            // start the first time and every second time after (1, 3, ...).
            // Without a box the robot leaves each time it is at an end.
            let (condition, occurrence) = match self.carried {
                0 => (String::new(), i / 2 + 1),
                _ => (", condition = \"p_box0_ee\"".to_string(), i + 1),
            };
            let _ = writeln!(
                t,
                "\n[[disturbances]]\nname = \"cone{i} is moved onto the route at c{x}_0\"\nwhen = {{ robot_in = \"c{end}_0\"{condition}, occurrence = {occurrence}, delay = {DRIVE_OFF_DELAY} }}\nmove = {{ cone{i} = \"c{x}_0\" }}",
                x = self.blocked_x(i)
            );
        }
    }
}

/// Seconds after the robot is ready to leave an end that a blockage
/// happens: it is driving by then, still in the end's cell at the
/// generator's 1 m/s (with 0.5 s it had reached the next cell, where a
/// 5-wide grid's first blockage lands).
const DRIVE_OFF_DELAY: f64 = 0.2;

fn cell_box(x: f64, y: f64) -> String {
    format!("[[{x:.1}, {:.1}], [{y:.1}, {:.1}]]", x + 1.0, y + 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parses(w: &GridWorkspace) -> crate::Scenario {
        let text = w.to_toml().expect("generates");
        crate::parse_scenario(&format!("{}.toml", w.name()), &text).unwrap_or_else(|e| panic!("{e}\n{text}"))
    }

    #[test]
    fn a_plain_grid_has_its_cells_and_a_shuttle() {
        let s = parses(&GridWorkspace::grid(5, 2));
        assert_eq!(s.regions.iter().filter(|r| r.name.starts_with('c')).count(), 10);
        let names: Vec<&str> = s.skills.iter().map(|k| k.name.as_str()).collect();
        assert_eq!(names, ["go_0_4", "go_4_0"]);
    }

    #[test]
    fn obstacles_carried_objects_and_blockages_are_all_there() {
        let w = GridWorkspace { obstacles: 3, carried: 1, blockages: 3, ..GridWorkspace::grid(10, 10) };
        let s = parses(&w);
        assert_eq!(s.objects.len(), 1 + 3 + 1);
        assert_eq!(s.disturbances.len(), 3);
        assert_eq!(s.task.goals.len(), 2);
        assert_eq!(w.floor_regions(), 100);
    }

    #[test]
    fn a_corridor_parks_its_obstacles_in_side_rooms() {
        let w = GridWorkspace { obstacles: 2, carried: 0, blockages: 1, ..GridWorkspace::grid(6, 1) };
        let s = parses(&w);
        assert!(s.region("bay0").is_some() && s.region("bay1").is_some());
        assert_eq!(w.floor_regions(), 8);
    }

    #[test]
    fn a_table_in_the_middle_is_a_hole_the_robot_drives_around() {
        let w = GridWorkspace::with_table_in_middle(4, 4);
        let s = parses(&w);
        assert_eq!(w.floor_regions(), 12);
        assert!(s.region("c1_1").is_none() && s.region("c2_2").is_none() && s.region("c0_3").is_some());
        let table = s.region("tmid").expect("the table");
        assert_eq!(table.reach.len(), 8, "{:?}", table.reach);
        assert_eq!(w.name(), "grid4x4_o1_c0_b1_t1_1_2x2");
        // The blockage lands on row 0 and the cone parks in the top row.
        assert_eq!(s.disturbances.len(), 1);
    }

    #[test]
    fn a_corridor_side_room_runs_along_the_corridor() {
        let w = GridWorkspace::corridor_with_side_room(6);
        let s = parses(&w);
        assert!((1..=4).all(|x| s.region(&format!("s{x}")).is_some()));
        assert_eq!(w.floor_regions(), 6 + 4 + 1);
        assert_eq!(w.name(), "grid6x1_o1_c0_b1_s1_4");
    }

    #[test]
    fn impossible_shapes_are_refused_with_the_reason() {
        let on_route = Hole { x: 1, y: 0, width: 1, height: 1 };
        let e = GridWorkspace { table_hole: Some(on_route), ..GridWorkspace::grid(4, 4) }.to_toml().unwrap_err();
        assert!(e.to_string().contains("off row 0"), "{e}");
        let room = SideRoom { from: 1, to: 3 };
        let e = GridWorkspace { side_room: Some(room), ..GridWorkspace::grid(4, 2) }.to_toml().unwrap_err();
        assert!(e.to_string().contains("needs a corridor"), "{e}");
        let e = GridWorkspace { obstacles: 0, carried: 0, blockages: 0, ..GridWorkspace::grid(1, 1) }
            .to_toml()
            .unwrap_err();
        assert!(e.to_string().contains("at least 2 x 1"), "{e}");
        let e = GridWorkspace { obstacles: 1, carried: 0, blockages: 2, ..GridWorkspace::grid(5, 2) }
            .to_toml()
            .unwrap_err();
        assert!(e.to_string().contains("blockages"), "{e}");
    }
}
