//! Everything mend writes from a large generated workspace parses again:
//! the compiled spec (near-linear in the regions), its conversions, and a
//! relaxed spec whose Formula 2 conjunction has a thousand literals.

mod common;

use common::{arg, mend, stderr, temp_dir};
use std::path::Path;

fn check(path: &Path) {
    let o = mend(&["check", arg(path)]);
    assert!(o.status.success(), "{} does not parse back: {}", path.display(), stderr(&o));
}

/// The inputs `[ENV_INIT]` sets true.
fn initial_inputs(spec: &str) -> Vec<String> {
    let section = spec.split("[ENV_INIT]\n").nth(1).and_then(|s| s.split("\n\n").next()).unwrap_or("");
    section.lines().filter(|l| !l.starts_with('!') && !l.starts_with('#')).map(str::to_string).collect()
}

#[test]
fn a_large_generated_spec_compiles_converts_and_relaxes_to_specs_that_parse() {
    let dir = temp_dir("large");
    let (toml, spec) = (dir.join("w.toml"), dir.join("w.structuredslugsplus"));
    let o = mend(&["gen", "--width", "16", "--height", "16", "--obstacles", "3", "--carried", "1", "-o", arg(&toml)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = mend(&["compile", arg(&toml), "-o", arg(&spec)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("1027 inputs"), "{}", stderr(&o));
    check(&spec);
    let text = std::fs::read_to_string(&spec).unwrap();
    // 256 cells, four objects on them: a square law would be ~300 k lines.
    assert!(text.lines().count() < 20_000, "{} lines", text.lines().count());
    for to in ["slugsin", "structuredslugs"] {
        let out = dir.join(format!("w.{to}"));
        let o = mend(&["convert", arg(&spec), "--to", to, "-o", arg(&out)]);
        assert!(o.status.success(), "{to}: {}", stderr(&o));
        check(&out);
    }
    // The first cone leaves its parking place: a static obstacle moved.
    let x = initial_inputs(&text);
    let parked = x.iter().find(|p| p.starts_with("p_cone0_")).expect("cone0 is somewhere").clone();
    let x_next: Vec<String> = x.iter().map(|p| if *p == parked { "p_cone0_c5_0".into() } else { p.clone() }).collect();
    let triplet = dir.join("t.json");
    let json = serde_json::json!({ "x": x, "y": [], "x_next": x_next });
    std::fs::write(&triplet, json.to_string()).unwrap();
    let relaxed = dir.join("relaxed.structuredslugsplus");
    let o = mend(&["relax", arg(&spec), "--triplet", arg(&triplet), "-o", arg(&relaxed)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains(&format!("{parked} -> {parked}'")), "{}", stderr(&o));
    check(&relaxed);
    let longest = std::fs::read_to_string(&relaxed).unwrap().lines().map(|l| l.matches(" & ").count()).max();
    assert!(longest > Some(1000), "the relaxed line has {longest:?} conjuncts");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_parse_error_on_a_huge_line_quotes_a_readable_piece_of_it() {
    let dir = temp_dir("huge_line");
    let path = dir.join("bad.structuredslugs");
    let conj: Vec<String> = (0..50_000).map(|_| "a".to_string()).collect();
    std::fs::write(&path, format!("[INPUT]\na\n\n[ENV_TRANS]\n{} & nope\n", conj.join(" & "))).unwrap();
    let o = mend(&["check", arg(&path)]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("unknown variable `nope`") && err.contains("bad.structuredslugs:5:"), "{err}");
    let widest = err.lines().map(|l| l.chars().count()).max().unwrap_or(0);
    assert!(widest < 400, "a line of {widest} characters in the message");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn gen_makes_a_table_hole_and_a_side_room_that_compile_and_synthesize() {
    let dir = temp_dir("gen_shapes");
    let shapes: [&[&str]; 2] = [
        &["--width", "4", "--height", "4", "--obstacles", "1", "--blockages", "1", "--table-hole", "1,1,2,2"],
        &["--width", "6", "--height", "1", "--obstacles", "1", "--blockages", "1", "--side-room", "1,4"],
    ];
    for (i, shape) in shapes.iter().enumerate() {
        let (toml, spec) = (dir.join(format!("{i}.toml")), dir.join(format!("{i}.structuredslugsplus")));
        let o = mend(&[&["gen"][..], shape, &["-o", arg(&toml)]].concat());
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(&toml).unwrap();
        assert!(if i == 0 { text.contains("tmid = ") && !text.contains("c1_1 =") } else { text.contains("s4 = ") });
        let o = mend(&["compile", arg(&toml), "-o", arg(&spec)]);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = mend(&["synth", arg(&spec), "--cooperativeGR1Strategy"]);
        assert!(stderr(&o).contains("realizable") && !stderr(&o).contains("unrealizable"), "{}", stderr(&o));
    }
    let o = mend(&["gen", "--width", "4", "--height", "4", "--table-hole", "1,0,2,2"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("off row 0"), "{}", stderr(&o));
    std::fs::remove_dir_all(&dir).ok();
}
