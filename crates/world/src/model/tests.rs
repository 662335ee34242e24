//! Propositions, object lookup and state placement.

use super::*;

fn obj(name: &str, cat: Category, locations: &[&str]) -> Object {
    Object {
        name: name.into(),
        category: cat,
        kind: RegionType::Mobile,
        locations: locations.iter().map(|s| s.to_string()).collect(),
        initial: None,
        source: None,
    }
}

#[test]
fn propositions_follow_objects_then_user_inputs() {
    let mut s = Scenario::new("t");
    let mut cup = obj("cup", Category::Controllable, &["t"]);
    cup.kind = RegionType::Manipulation;
    s.objects.push(cup);
    s.objects.push(obj("robot", Category::Controllable, &["a", "b"]));
    s.objects.push(obj("obs", Category::Uncontrollable, &["a", "b"]));
    s.user_inputs.push(UserInput { name: "go".into(), initial: false, description: None, source: None });
    let names: Vec<String> = s.propositions().into_iter().map(|p| p.name).collect();
    assert_eq!(names, ["p_robot_a", "p_robot_b", "p_obs_a", "p_obs_b", "p_cup_t", "go"]);
    assert_eq!(s.robot().map(|o| o.name.as_str()), Some("robot"));
    assert_eq!(s.locate("p_obs_b").map(|(o, l)| (o.name.as_str(), l)), Some(("obs", "b")));
    assert!(s.locate("go").is_none());
}

#[test]
fn locate_agrees_with_spelling_every_proposition() {
    // Object names that prefix one another, and locations with underscores.
    let mut s = Scenario::new("t");
    s.objects.push(obj("box", Category::Uncontrollable, &["2_t1", "a"]));
    s.objects.push(obj("box_2", Category::Uncontrollable, &["t1", "b_c"]));
    let spelled = |prop: &str| {
        s.objects
            .iter()
            .find_map(|o| o.locations.iter().find(|l| o.prop(l) == prop).map(|l| (o.name.clone(), l.clone())))
    };
    for prop in ["p_box_2_t1", "p_box_a", "p_box_2_b_c", "p_box_2_a", "p_box_", "p_", "box_a", "p_box_2_t2", ""] {
        let found = s.locate(prop).map(|(o, l)| (o.name.clone(), l.to_string()));
        assert_eq!(found, spelled(prop), "{prop}");
    }
    assert_eq!(s.locate("p_box_2_b_c").map(|(o, l)| (o.name.as_str(), l)), Some(("box_2", "b_c")));
}

#[test]
fn place_sets_one_location_and_clears_the_others() {
    let o = obj("robot", Category::Controllable, &["a", "b", "c"]);
    let mut st = State::new();
    st.place(&o, "b");
    assert_eq!(st.get("p_robot_b"), Some(true));
    assert_eq!(st.get("p_robot_a"), Some(false));
    assert_eq!(st.to_string(), "{p_robot_b}");
    assert!(st.holds_in(&InputState::from_true(["p_robot_b", "x"])));
    assert!(!st.holds_in(&InputState::from_true(["p_robot_a", "p_robot_b"])));
}
