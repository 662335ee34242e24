//! The motion planner from the outside: corridors, turns, blocked and
//! narrow connections, determinism, random layouts, and the paper's
//! factory-like workspace (Section V).

use mend_sim::geometry::{distance, lerp};
use mend_sim::{PlanError, PlaneBox, Point, Polyline, Prm, PrmConfig, Reason, Workspace};
use proptest::prelude::*;

fn bx(x0: f64, y0: f64, x1: f64, y1: f64) -> PlaneBox {
    PlaneBox::new([x0, y0], [x1, y1]).unwrap()
}

fn config(seed: u64) -> PrmConfig {
    PrmConfig { seed, samples: 200, min_samples_per_region: 20, ..PrmConfig::default() }
}

fn build(bounds: PlaneBox, regions: &[PlaneBox], obstacles: &[PlaneBox], seed: u64) -> Prm {
    let ws = Workspace { bounds, regions: regions.to_vec(), obstacles: obstacles.to_vec() };
    Prm::build(ws, config(seed)).unwrap()
}

/// Checked independently of the planner's own exact test: points every
/// `step` along each segment lie in an allowed box (grown by `slack`), and
/// no segment touches an obstacle.
fn assert_within(path: &Polyline, allowed: &[PlaneBox], obstacles: &[PlaneBox]) {
    let slack = 1e-7;
    for (a, b) in path.segments() {
        for o in obstacles {
            assert!(!o.touches_segment(a, b), "segment {a:?} -> {b:?} touches obstacle {o:?}");
        }
        let n = 400;
        for i in 0..=n {
            let q = lerp(a, b, i as f64 / n as f64);
            assert!(
                allowed.iter().any(|r| r.contains_eps(q, slack)),
                "{q:?} of {a:?} -> {b:?} leaves the allowed regions"
            );
        }
    }
}

/// Densely sampled, the path moves through `route` in order: each point
/// lies in the current region or the next, and each region is visited.
fn assert_follows(path: &Polyline, route: &[PlaneBox]) {
    let slack = 1e-7;
    let mut stage = 0;
    let mut visited = vec![false; route.len()];
    let n = 2000;
    for i in 0..=n {
        let q = path.point_at(path.length() * i as f64 / n as f64);
        loop {
            let here = (stage..route.len().min(stage + 2)).find(|&r| route[r].contains_eps(q, slack));
            match here {
                Some(r) => {
                    visited[r] = true;
                    if r > stage && !route[stage].contains_eps(q, slack) {
                        stage = r;
                    }
                    break;
                }
                None if stage + 2 < route.len() && route[stage + 2].contains_eps(q, slack) => stage += 1,
                None => panic!("{q:?} is outside regions {stage} and {} of the route", stage + 1),
            }
        }
    }
    assert!(visited.iter().all(|v| *v), "regions visited: {visited:?}");
    assert!(route[route.len() - 1].contains_eps(path.end(), slack));
}

#[test]
fn a_straight_corridor_of_three_boxes_is_driven_straight() {
    let regions = [bx(0.0, 0.0, 2.0, 1.0), bx(2.0, 0.0, 4.0, 1.0), bx(4.0, 0.0, 6.0, 1.0)];
    let prm = build(bx(0.0, 0.0, 6.0, 1.0), &regions, &[], 1);
    let path = prm.path([0.5, 0.5], [5.5, 0.5], &regions).unwrap().unwrap();
    assert_eq!(path.points(), &[[0.5, 0.5], [5.5, 0.5]]);
    assert_eq!(path.length(), 5.0);
    let through = prm.path_through([0.5, 0.5], &regions, None).unwrap().unwrap();
    assert_follows(&through, &regions);
    assert!((through.length() - distance([0.5, 0.5], [5.0, 0.5])).abs() < 1e-9, "{through:?}");
}

fn l_shape() -> [PlaneBox; 3] {
    [bx(0.0, 0.0, 1.0, 1.0), bx(1.0, 0.0, 3.0, 1.0), bx(2.0, 1.0, 3.0, 3.0)]
}

#[test]
fn an_l_shaped_route_turns_the_corner() {
    let regions = l_shape();
    let prm = build(bx(0.0, 0.0, 3.0, 3.0), &regions, &[], 2);
    let (from, to) = ([0.5, 0.5], [2.5, 2.5]);
    let path = prm.path(from, to, &regions).unwrap().unwrap();
    assert_within(&path, &regions, &[]);
    assert!(path.points().len() >= 3, "the straight line leaves the L: {path:?}");
    // Not much longer than the shortest way, around the inner corner (2, 1).
    let shortest = distance(from, [2.0, 1.0]) + distance([2.0, 1.0], to);
    assert!(path.length() < shortest * 1.15, "{} vs {shortest}", path.length());
    let through = prm.path_through(from, &regions, None).unwrap().unwrap();
    assert_within(&through, &regions, &[]);
    assert_follows(&through, &regions);
    assert_eq!(through.end(), regions[2].center());
}

#[test]
fn a_route_through_a_blocked_connection_is_none() {
    let regions = l_shape();
    // Covers the middle box from wall to wall.
    let wall = bx(1.5, -0.5, 1.7, 1.5);
    let prm = build(bx(0.0, 0.0, 3.0, 3.0), &regions, &[wall], 3);
    assert_eq!(prm.path([0.5, 0.5], [2.5, 2.5], &regions).unwrap(), None);
    assert_eq!(prm.path_through([0.5, 0.5], &regions, None).unwrap(), None);
    // Still possible on either side of the wall.
    assert!(prm.path([0.5, 0.5], [1.2, 0.9], &regions).unwrap().is_some());
    assert_eq!(prm.feasible(&regions[1], &regions[2], &[]).unwrap().reason, Reason::PathFound);
    // The same wall as an obstacle of the moment.
    let mut open = build(bx(0.0, 0.0, 3.0, 3.0), &regions, &[], 3);
    assert!(open.path([0.5, 0.5], [2.5, 2.5], &regions).unwrap().is_some());
    open.set_obstacles(vec![wall]).unwrap();
    assert_eq!(open.path([0.5, 0.5], [2.5, 2.5], &regions).unwrap(), None);
}

#[test]
fn a_narrow_passage_where_two_boxes_touch_is_found() {
    // The boxes share x = 1 for y in [0.9999, 1]: a door 0.01 % of the room wide.
    let a = bx(0.0, 0.0, 1.0, 1.0);
    let b = bx(1.0, 0.9999, 2.0, 2.0);
    for seed in 0..5 {
        let prm = build(bx(0.0, 0.0, 2.0, 2.0), &[a, b], &[], seed);
        let path = prm.path(a.center(), b.center(), &[a, b]).unwrap().unwrap();
        assert_within(&path, &[a, b], &[]);
        let f = prm.feasible(&a, &b, &[]).unwrap();
        assert!(f.feasible, "seed {seed}: {f:?}");
        assert_within(f.path.as_ref().unwrap(), &[a, b], &[]);
    }
}

#[test]
fn a_passage_made_narrow_by_an_obstacle_of_the_moment_is_found() {
    let room = bx(0.0, 0.0, 4.0, 2.0);
    let mut prm = build(room, &[room], &[], 4);
    // Leaves a gap of 0.02 at the top that no random sample is likely in.
    let cone = bx(1.9, 0.0, 2.1, 1.98);
    prm.set_obstacles(vec![cone]).unwrap();
    let path = prm.path([0.5, 0.5], [3.5, 0.5], &[room]).unwrap().unwrap();
    assert_within(&path, &[room], &[cone]);
}

#[test]
fn boxes_meeting_at_a_corner_give_no_path() {
    let a = bx(0.0, 0.0, 1.0, 1.0);
    let b = bx(1.0, 1.0, 2.0, 2.0);
    let prm = build(bx(0.0, 0.0, 2.0, 2.0), &[a, b], &[], 5);
    // The segment between the centers runs through the shared corner.
    assert_eq!(prm.path(a.center(), b.center(), &[a, b]).unwrap(), None);
    assert_eq!(prm.feasible(&a, &b, &[]).unwrap().reason, Reason::CornerOnly);
}

#[test]
fn same_seed_same_roadmap_and_path() {
    let regions = l_shape();
    let cone = [bx(1.8, 0.3, 2.2, 0.7)];
    let one = build(bx(0.0, 0.0, 3.0, 3.0), &regions, &cone, 77);
    let two = build(bx(0.0, 0.0, 3.0, 3.0), &regions, &cone, 77);
    assert_eq!(one.nodes(), two.nodes());
    assert_eq!(one.edges().collect::<Vec<_>>(), two.edges().collect::<Vec<_>>());
    let p1 = one.path([0.2, 0.8], [2.9, 2.9], &regions).unwrap();
    let p2 = two.path([0.2, 0.8], [2.9, 2.9], &regions).unwrap();
    assert!(p1.is_some());
    assert_eq!(p1, p2);
    let other = build(bx(0.0, 0.0, 3.0, 3.0), &regions, &cone, 78);
    assert_ne!(one.nodes(), other.nodes(), "the seed is used");
}

#[test]
fn errors_instead_of_panics_on_bad_input() {
    let prm = build(bx(0.0, 0.0, 2.0, 1.0), &[], &[], 6);
    let all = [bx(0.0, 0.0, 2.0, 1.0)];
    assert!(matches!(prm.path([3.0, 0.5], [1.0, 0.5], &all), Err(PlanError::StartNotFree { .. })));
    assert!(matches!(prm.path([0.5, 0.5], [f64::INFINITY, 0.5], &all), Err(PlanError::Geometry(_))));
    let inverted = PlaneBox { min: [1.0, 1.0], max: [0.0, 0.0] };
    assert!(matches!(prm.path([0.5, 0.5], [1.0, 0.5], &[inverted]), Err(PlanError::Geometry(_))));
    assert!(matches!(prm.feasible(&inverted, &all[0], &[]), Err(PlanError::Geometry(_))));
}

/// The demonstration workspace of the paper, laid out as a ring around the
/// middle region: x0 (assembly side, left), x2 (middle), x4 (loading side,
/// right), x1 across the top and x3 across the bottom. `move_1` and
/// `move_2` go through x2; the repaired skills go around it.
fn factory() -> [PlaneBox; 5] {
    [
        bx(0.0, 1.0, 2.0, 3.0), // x0
        bx(0.0, 3.0, 6.0, 4.0), // x1
        bx(2.0, 1.0, 4.0, 3.0), // x2
        bx(0.0, 0.0, 6.0, 1.0), // x3
        bx(4.0, 1.0, 6.0, 3.0), // x4
    ]
}

#[test]
fn factory_with_the_cone_in_x2_goes_around_it() {
    let x = factory();
    let prm =
        Prm::build(Workspace { bounds: bx(0.0, 0.0, 6.0, 4.0), regions: x.to_vec(), obstacles: vec![] }, config(9))
            .unwrap();
    // Constraint 1 of the paper: the base may not share a region with the
    // cone, so all of x2 is an obstacle.
    let cone_region = [x[2]];
    for (from, to) in [(4, 1), (1, 0), (0, 3), (3, 4)] {
        let f = prm.feasible(&x[from], &x[to], &cone_region).unwrap();
        assert!(f.feasible, "x{from} -> x{to}: {f:?}");
        let path = f.path.unwrap();
        assert_within(&path, &[x[from], x[to]], &cone_region);
        assert!(!x[from].contains(path.end()) && x[to].contains(path.end()));
    }
    assert_eq!(prm.feasible(&x[4], &x[2], &cone_region).unwrap().reason, Reason::GoalBlocked);
    assert_eq!(prm.feasible(&x[0], &x[4], &cone_region).unwrap().reason, Reason::Disjoint);

    let mut prm = prm;
    prm.set_obstacles(cone_region.to_vec()).unwrap();
    // move_5: x4 -> x1 -> x0; move_6, move_7: x0 -> x3 -> x4.
    let move5 = [x[4], x[1], x[0]];
    let p5 = prm.path_through(x[4].center(), &move5, None).unwrap().unwrap();
    assert_within(&p5, &move5, &cone_region);
    assert_follows(&p5, &move5);
    let move67 = [x[0], x[3], x[4]];
    let p67 = prm.path_through(p5.end(), &move67, None).unwrap().unwrap();
    assert_within(&p67, &move67, &cone_region);
    assert_follows(&p67, &move67);
    assert_eq!(p67.end(), x[4].center());
    // move_2 (x4 -> x2 -> x0) is what the cone broke.
    assert_eq!(prm.path_through(x[4].center(), &[x[4], x[2], x[0]], None).unwrap(), None);
}

#[test]
fn factory_with_a_small_cone_footprint_drives_move_2_around_it() {
    let x = factory();
    let cone = bx(2.8, 1.6, 3.2, 2.4);
    let prm = Prm::build(
        Workspace { bounds: bx(0.0, 0.0, 6.0, 4.0), regions: x.to_vec(), obstacles: vec![cone] },
        config(10),
    )
    .unwrap();
    let move2 = [x[4], x[2], x[0]];
    let goal = [0.5, 2.0];
    let path = prm.path_through(x[4].center(), &move2, Some(goal)).unwrap().unwrap();
    assert_within(&path, &move2, &[cone]);
    assert_follows(&path, &move2);
    assert_eq!(path.end(), goal);
    // Close to the shortest way around the cone's corners.
    let shortest = distance(x[4].center(), [3.2 + 1e-3, 2.4]) + 0.4 + distance([2.8, 2.4], goal);
    assert!(path.length() < shortest * 1.05, "{} vs {shortest}", path.length());
}

/// A 4 x 3 grid of unit cells; `cells` picks the allowed ones.
fn grid_cell(i: usize) -> PlaneBox {
    let (cx, cy) = ((i % 4) as f64, (i / 4) as f64);
    bx(cx, cy, cx + 1.0, cy + 1.0)
}

fn layout() -> impl Strategy<Value = (Vec<usize>, Vec<PlaneBox>, Point, Point, u64)> {
    let cells = proptest::sample::subsequence((0..12).collect::<Vec<_>>(), 2..=12);
    let obstacle =
        (0.0..4.0f64, 0.0..3.0f64, 0.05..0.8f64, 0.05..0.8f64).prop_map(|(x, y, w, h)| bx(x, y, x + w, y + h));
    let obstacles = proptest::collection::vec(obstacle, 0..4);
    let unit = (0.0..1.0f64, 0.0..1.0f64);
    (cells, obstacles, unit.clone(), unit, any::<u64>()).prop_map(|(cells, obstacles, s, g, seed)| {
        // Start and goal inside the first and last allowed cell.
        let (a, b) = (grid_cell(cells[0]), grid_cell(cells[cells.len() - 1]));
        let from = [a.min[0] + s.0, a.min[1] + s.1];
        let to = [b.min[0] + g.0, b.min[1] + g.1];
        (cells, obstacles, from, to, seed)
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_returned_path_stays_in_the_allowed_cells_and_off_the_obstacles(
        (cells, obstacles, from, to, seed) in layout()
    ) {
        let all: Vec<PlaneBox> = (0..12).map(grid_cell).collect();
        let ws = Workspace { bounds: bx(0.0, 0.0, 4.0, 3.0), regions: all, obstacles: vec![] };
        let cfg = PrmConfig { seed, samples: 150, min_samples_per_region: 10, ..PrmConfig::default() };
        let mut prm = Prm::build(ws, cfg).unwrap();
        prm.set_obstacles(obstacles.clone()).unwrap();
        let allowed: Vec<PlaneBox> = cells.iter().map(|&i| grid_cell(i)).collect();
        match prm.path(from, to, &allowed) {
            Ok(Some(path)) => {
                prop_assert_eq!(path.start(), from);
                prop_assert_eq!(path.end(), to);
                assert_within(&path, &allowed, &obstacles);
            }
            Ok(None) => {}
            Err(PlanError::StartNotFree { .. } | PlanError::GoalNotFree { .. }) => {
                prop_assert!(obstacles.iter().any(|o| o.contains(from) || o.contains(to)));
            }
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
        if let (Some(first), Some(last)) = (allowed.first(), allowed.last()) {
            let f = prm.feasible(first, last, &[]).unwrap();
            if let Some(path) = &f.path {
                assert_within(path, &[*first, *last], &obstacles);
            }
        }
    }
}
