use super::*;
use crate::geometry::GeometryError;
use crate::geometry::{distance, segment_is_free};

fn bx(x0: f64, y0: f64, x1: f64, y1: f64) -> PlaneBox {
    PlaneBox::new([x0, y0], [x1, y1]).unwrap()
}

fn small() -> PrmConfig {
    PrmConfig { samples: 120, min_samples_per_region: 15, ..PrmConfig::default() }
}

fn prm(bounds: PlaneBox, regions: Vec<PlaneBox>, obstacles: Vec<PlaneBox>) -> Prm {
    Prm::build(Workspace { bounds, regions, obstacles }, small()).unwrap()
}

/// Every segment of the path within `allowed` and clear of `obstacles`.
fn assert_valid(p: &Prm, path: &Polyline, allowed: &[PlaneBox], obstacles: &[PlaneBox]) {
    for (a, b) in path.segments() {
        assert!(segment_is_free(a, b, allowed, obstacles, p.tol), "segment {a:?} -> {b:?} leaves the free space");
    }
}

#[test]
fn an_empty_region_list_means_the_whole_bounds() {
    let p = prm(bx(0.0, 0.0, 4.0, 2.0), vec![], vec![]);
    assert_eq!(p.workspace().regions, vec![bx(0.0, 0.0, 4.0, 2.0)]);
    let path = p.path([0.5, 0.5], [3.5, 1.5], &p.workspace().regions.clone()).unwrap().unwrap();
    // An empty convex region: smoothing leaves the straight line.
    assert_eq!(path.points(), &[[0.5, 0.5], [3.5, 1.5]]);
}

#[test]
fn a_path_around_an_obstacle_touches_it_nowhere() {
    let cone = bx(1.5, 0.0, 2.5, 1.5);
    let p = prm(bx(0.0, 0.0, 4.0, 2.0), vec![], vec![cone]);
    let all = p.workspace().regions.clone();
    let path = p.path([0.5, 0.5], [3.5, 0.5], &all).unwrap().unwrap();
    assert_valid(&p, &path, &all, &[cone]);
    assert!(path.length() > 3.0 + 1e-9, "cannot be the straight line");
    assert_eq!(path.start(), [0.5, 0.5]);
    assert_eq!(path.end(), [3.5, 0.5]);
}

#[test]
fn current_obstacles_apply_to_later_queries() {
    let mut p = prm(bx(0.0, 0.0, 4.0, 1.0), vec![], vec![]);
    let all = p.workspace().regions.clone();
    assert!(p.path([0.5, 0.5], [3.5, 0.5], &all).unwrap().is_some());
    p.set_obstacles(vec![bx(2.0, 0.0, 2.1, 1.0)]).unwrap();
    assert_eq!(p.path([0.5, 0.5], [3.5, 0.5], &all).unwrap(), None, "a wall across the corridor");
    assert!(!p.is_free([2.05, 0.5], &all));
    p.set_obstacles(vec![bx(2.0, 0.0, 2.1, 0.9)]).unwrap();
    let path = p.path([0.5, 0.5], [3.5, 0.5], &all).unwrap().unwrap();
    assert_valid(&p, &path, &all, p.obstacles());
    assert!(p.set_obstacles(vec![PlaneBox { min: [1.0, 0.0], max: [0.0, 1.0] }]).is_err());
}

#[test]
fn end_points_outside_the_free_space_are_errors() {
    let p = prm(bx(0.0, 0.0, 4.0, 1.0), vec![], vec![bx(1.0, 0.0, 1.5, 0.5)]);
    let all = p.workspace().regions.clone();
    assert!(matches!(p.path([1.2, 0.2], [3.0, 0.5], &all), Err(PlanError::StartNotFree { .. })));
    assert!(matches!(p.path([0.2, 0.2], [5.0, 0.5], &all), Err(PlanError::GoalNotFree { .. })));
    assert!(matches!(p.path([0.2, f64::NAN], [3.0, 0.5], &all), Err(PlanError::Geometry(_))));
    assert_eq!(p.path([0.2, 0.2], [3.0, 0.5], &[]), Err(PlanError::NoAllowedRegions));
    assert_eq!(p.path_through([0.2, 0.2], &[], None), Err(PlanError::EmptyRoute));
}

#[test]
fn bad_workspaces_and_settings_are_errors() {
    let bounds = bx(0.0, 0.0, 4.0, 4.0);
    let build = |regions: Vec<PlaneBox>, config: PrmConfig| {
        Prm::build(Workspace { bounds, regions, obstacles: vec![] }, config)
    };
    assert!(matches!(build(vec![bx(1.0, 1.0, 1.0, 3.0)], small()), Err(PlanError::DegenerateRegion { index: 0, .. })));
    assert!(matches!(build(vec![bx(3.0, 3.0, 5.0, 4.0)], small()), Err(PlanError::OutsideWorkspace { index: 0, .. })));
    let inverted = PlaneBox { min: [2.0, 0.0], max: [1.0, 1.0] };
    assert!(matches!(build(vec![inverted], small()), Err(PlanError::Geometry(GeometryError::Inverted { .. }))));
    let zero_k = PrmConfig { neighbors: 0, ..small() };
    assert!(matches!(build(vec![], zero_k), Err(PlanError::Config { name: "neighbors", .. })));
    let bad_margin = PrmConfig { junction_margin: Some(-1.0), ..small() };
    assert!(matches!(build(vec![], bad_margin), Err(PlanError::Config { name: "junction_margin", .. })));
    let flat = Workspace { bounds: bx(0.0, 0.0, 4.0, 0.0), regions: vec![], obstacles: vec![] };
    assert!(matches!(Prm::build(flat, small()), Err(PlanError::DegenerateWorkspace { .. })));
    let nan_obstacle =
        Workspace { bounds, regions: vec![], obstacles: vec![PlaneBox { min: [0.0, 0.0], max: [f64::NAN, 1.0] }] };
    assert!(matches!(Prm::build(nan_obstacle, small()), Err(PlanError::Geometry(GeometryError::NotFinite { .. }))));
}

#[test]
fn feasibility_reasons() {
    let a = bx(0.0, 0.0, 1.0, 1.0);
    let b = bx(1.0, 0.0, 2.0, 1.0);
    let diag = bx(1.0, 1.0, 2.0, 2.0);
    let far = bx(3.0, 0.0, 4.0, 1.0);
    let p = prm(bx(0.0, 0.0, 4.0, 2.0), vec![a, b, diag, far], vec![]);
    let yes = p.feasible(&a, &b, &[]).unwrap();
    assert!(yes.feasible);
    assert_eq!(yes.reason, Reason::PathFound);
    let path = yes.path.unwrap();
    assert_eq!(path.start(), a.center());
    assert!(b.contains(path.end()) && !a.contains(path.end()));
    assert_valid(&p, &path, &[a, b], &[]);

    assert_eq!(p.feasible(&a, &diag, &[]).unwrap(), TransitionVerdict::no(Reason::CornerOnly));
    assert_eq!(p.feasible(&a, &far, &[]).unwrap(), TransitionVerdict::no(Reason::Disjoint));
    assert_eq!(p.feasible(&a, &b, &[b]).unwrap(), TransitionVerdict::no(Reason::GoalBlocked));
    assert_eq!(p.feasible(&a, &b, &[a]).unwrap(), TransitionVerdict::no(Reason::StartBlocked));
    // A wall on the shared face.
    let wall = bx(0.95, 0.0, 1.05, 1.0);
    assert_eq!(p.feasible(&a, &b, &[wall]).unwrap(), TransitionVerdict::no(Reason::NoPath));
    // Blocked center: the start moves to a free node.
    let center_block = bx(0.4, 0.4, 0.6, 0.6);
    let moved = p.feasible(&a, &b, &[center_block]).unwrap();
    assert!(moved.feasible);
    let start = moved.path.as_ref().unwrap().start();
    assert!(a.contains(start) && !center_block.contains(start));
    // The outside of the roadmap is no place to ask about.
    let outside = bx(2.0, 1.0, 4.0, 2.0);
    assert!(matches!(p.feasible(&a, &outside, &[]), Err(PlanError::NotInRoadmap { .. })));
}

#[test]
fn feasibility_from_a_given_pose() {
    let a = bx(0.0, 0.0, 1.0, 1.0);
    let b = bx(1.0, 0.0, 2.0, 1.0);
    let p = prm(bx(0.0, 0.0, 2.0, 1.0), vec![a, b], vec![]);
    let f = p.feasible_from([0.1, 0.9], &a, &b, &[]).unwrap();
    assert!(f.feasible);
    assert_eq!(f.path.unwrap().start(), [0.1, 0.9]);
    assert!(matches!(p.feasible_from([1.5, 0.5], &a, &b, &[]), Err(PlanError::StartNotFree { .. })));
    let f = p.feasible_from([0.1, 0.9], &a, &b, &[bx(0.0, 0.8, 0.2, 1.0)]).unwrap();
    assert_eq!(f.reason, Reason::StartBlocked);
}

#[test]
fn standalone_transition_check_builds_its_own_roadmap() {
    let a = bx(0.0, 0.0, 1.0, 1.0);
    let b = bx(1.0, 0.45, 3.0, 0.55);
    let f = check_transition(&a, &b, &[], &small()).unwrap();
    assert!(f.feasible, "{f:?}");
    // Only the entrance matters: any point of `b` past the face will do.
    let deep = bx(1.5, 0.4, 1.6, 0.6);
    assert!(check_transition(&a, &b, &[deep], &small()).unwrap().feasible);
    let entrance = bx(1.0, 0.4, 1.1, 0.6);
    assert_eq!(check_transition(&a, &b, &[entrance], &small()).unwrap().reason, Reason::NoPath);
}

#[test]
fn route_ending_in_a_blocked_center_stops_past_the_previous_region() {
    let a = bx(0.0, 0.0, 1.0, 1.0);
    let b = bx(1.0, 0.0, 2.0, 1.0);
    let p = prm(bx(0.0, 0.0, 2.0, 1.0), vec![a, b], vec![bx(1.4, 0.4, 1.6, 0.6)]);
    let path = p.path_through([0.5, 0.5], &[a, b], None).unwrap().unwrap();
    let end = path.end();
    assert!(b.contains(end) && end[0] > 1.0, "{end:?}");
    assert_valid(&p, &path, &[a, b], &p.workspace().obstacles);
    // With an explicit goal the path ends there.
    let path = p.path_through([0.5, 0.5], &[a, b], Some([1.9, 0.9])).unwrap().unwrap();
    assert_eq!(path.end(), [1.9, 0.9]);
    assert!(matches!(p.path_through([0.5, 0.5], &[a, b], Some([0.9, 0.9])), Err(PlanError::GoalNotFree { .. })));
    assert!(matches!(p.path_through([1.5, 0.9], &[a, b], None), Err(PlanError::StartNotFree { .. })));
}

#[test]
fn a_one_region_route_stays_in_it() {
    let a = bx(0.0, 0.0, 1.0, 1.0);
    let b = bx(1.0, 0.0, 2.0, 1.0);
    let p = prm(bx(0.0, 0.0, 2.0, 1.0), vec![a, b], vec![]);
    let path = p.path_through([0.1, 0.1], &[a], None).unwrap().unwrap();
    assert_eq!(path.points(), &[[0.1, 0.1], [0.5, 0.5]]);
    assert!((path.length() - distance([0.1, 0.1], [0.5, 0.5])).abs() < 1e-12);
}

#[test]
fn the_part_of_a_target_outside_the_source() {
    let from = bx(0.0, 0.0, 2.0, 2.0);
    assert_eq!(pieces_outside(&bx(2.0, 0.0, 3.0, 1.0), &from), vec![bx(2.0, 0.0, 3.0, 1.0)]);
    let around = pieces_outside(&bx(-1.0, -1.0, 3.0, 3.0), &from);
    assert_eq!(around.len(), 4);
    assert!(pieces_outside(&bx(0.5, 0.5, 1.0, 1.0), &from).is_empty());
}
