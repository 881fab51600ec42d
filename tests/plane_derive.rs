//! Derivations with plane rules (U22): `derive` steps them on a region and its record replays
//! to the same region; `mgr explore --derive` enumerates them with canonical keys, counted
//! against a brute-force oracle that knows nothing of regions — the subsets of a field of
//! squares up to the field's eight symmetries — and a design of the other algebra is refused.

use std::collections::BTreeSet;
use std::sync::Arc;

use mgr::diag::SourceFile;
use mgr::eval::design::Design;
use mgr::eval::{run_source, Loader, Outcome, Value};
use mgr::explore::canon::design_key;
use mgr::geom::Similarity;
use mgr::shape::region::Region;

/// A 3×3 field of unit squares two apart (so each stays a region of its own), each with a
/// labelled centre, and a rule that makes the square under a centre a pocket.
const FIELD: &str = r#"
fn cell(x, y) { region(polygon([(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)])) + label(point(x + 0.5, y + 0.5), "o") }
fn pocket(x, y) { region(polygon([(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)]), "pocket") }
let field = sum(for i in 0..9 { cell(2 * (i % 3), 2 * floor(i / 3)) })
rule mark: cell(0, 0) => pocket(0, 0) with group: "isometry", reflections: true, labels: ["pocket"]
"#;

fn run(src: &str) -> Outcome {
    run_source(&SourceFile::new("test.mgr", src), Loader::default())
}

fn rendered(o: &Outcome) -> String {
    o.diagnostics.iter().map(|d| d.render_plain()).collect()
}

fn value(o: &Outcome, name: &str) -> Value {
    o.env
        .as_ref()
        .and_then(|e| e.get(name))
        .unwrap_or_else(|| panic!("`{name}` is defined: {}", rendered(o)))
}

/// The oracle: cell (i, j) is bit 3j + i; the field's symmetries permute the cells.
fn symmetries() -> Vec<impl Fn(usize, usize) -> (usize, usize)> {
    (0..8)
        .map(|s| {
            move |i: usize, j: usize| {
                let (i, j) = if s & 4 != 0 { (j, i) } else { (i, j) };
                let i = if s & 1 != 0 { 2 - i } else { i };
                let j = if s & 2 != 0 { 2 - j } else { j };
                (i, j)
            }
        })
        .collect()
}

/// The least image of a set of cells under the field's symmetries.
fn orbit_key(cells: u16) -> u16 {
    symmetries()
        .iter()
        .map(|f| {
            (0..9)
                .filter(|b| cells & (1 << b) != 0)
                .map(|b| {
                    let (i, j) = f(b % 3, b / 3);
                    1u16 << (3 * j + i)
                })
                .sum::<u16>()
        })
        .min()
        .unwrap_or(0)
}

/// Distinct sets of `k` cells up to symmetry, for each `k`.
fn oracle_counts() -> Vec<usize> {
    let mut by_size = vec![BTreeSet::new(); 10];
    for cells in 0u16..512 {
        by_size[cells.count_ones() as usize].insert(orbit_key(cells));
    }
    by_size.iter().map(BTreeSet::len).collect()
}

/// Which cells of a design are pockets, read from its `pocket` layer.
fn pocket_cells(r: &Region) -> u16 {
    let pockets: Vec<Region> = r
        .layers()
        .iter()
        .filter(|l| l.label.as_deref() == Some("pocket"))
        .map(|l| Region::fill(&l.boundary))
        .collect();
    (0..9)
        .filter(|b| {
            let centre = glam::DVec2::new(2.0 * (b % 3) as f64 + 0.5, 2.0 * (b / 3) as f64 + 0.5);
            pockets.iter().any(|p| p.contains(centre))
        })
        .map(|b| 1u16 << b)
        .sum()
}

#[test]
fn the_oracle_counts_what_burnside_gives() {
    // 102 two-colourings of a 3×3 board up to its symmetries, 1 + 3 + 8 + 16 + 23 + ... .
    let counts = oracle_counts();
    assert_eq!(counts, [1, 3, 8, 16, 23, 23, 16, 8, 3, 1]);
    assert_eq!(counts.iter().sum::<usize>(), 102);
}

#[test]
fn enumeration_of_a_field_of_squares_matches_the_oracle() {
    let o = run(FIELD);
    let Value::Region(field) = value(&o, "field") else {
        panic!("the field is a region")
    };
    let Value::Rule(mark) = value(&o, "mark") else {
        panic!("mark is a rule")
    };
    let depth = 4;
    let lang = mgr::explore::derive::enumerate(
        &Design::Plane(field.clone()),
        &[(*mark).clone()],
        depth,
        10_000,
    )
    .expect("enumerates");
    assert_eq!(lang.counts, oracle_counts()[..=depth], "designs per depth");
    // Each design is a different orbit of the oracle's, of the size its depth says: keys
    // neither merge designs that differ nor split congruent ones.
    let mut orbits = BTreeSet::new();
    for d in &lang.designs {
        let cells = pocket_cells(d.shape.plane().expect("regions"));
        assert_eq!(cells.count_ones() as usize, d.depth, "design {}", d.id);
        assert!(orbits.insert(orbit_key(cells)), "design {} repeats", d.id);
    }
    // The key of a design is the key of its images under the rule's group.
    let d = lang.designs.last().expect("a design").shape.clone();
    let group = mark.group;
    let turned = Similarity::rotate(std::f64::consts::FRAC_PI_2, glam::DVec2::new(3.0, 1.0))
        .then(&Similarity::translate(glam::DVec2::new(-17.25, 4.5)));
    let mirrored = Similarity::reflect(glam::DVec2::ZERO, glam::DVec2::new(1.0, 1.0));
    for t in [turned, mirrored] {
        let image = Design::Plane(Arc::new(d.plane().expect("a region").transform(&t)));
        assert_eq!(design_key(&image, &group), design_key(&d, &group));
    }
    assert_ne!(
        design_key(&d, &group),
        design_key(&Design::Plane(field), &group)
    );
}

#[test]
fn derive_steps_plane_rules_and_its_record_replays() {
    let src = format!(
        "{FIELD}\nlet d = derive(field, [mark, mark, all(mark)], \"random\", 7)\nprint(d.steps, area(d.shape))\n"
    );
    let o = run(&src);
    assert!(!o.has_errors(), "{}", rendered(&o));
    assert_eq!(o.printed, ["3 9 mm^2"]);
    let Value::Derivation(d) = value(&o, "d") else {
        panic!("a derivation")
    };
    let last = d.last();
    assert_eq!(
        pocket_cells(last.plane().expect("a region")),
        0x1ff,
        "all nine are pockets"
    );
    assert_eq!(
        pocket_cells(d.steps[1].after.plane().expect("a region")).count_ones(),
        2
    );
    assert!(
        d.steps[2].rule.parallel,
        "the last step applies every match"
    );
    let program = mgr::eval::replay::to_program(&d, "planes");
    let replayed = run(&program);
    assert!(!replayed.has_errors(), "{}\n{program}", rendered(&replayed));
    let Some(Value::List(items)) = replayed.emits.last().map(|e| e.value.clone()) else {
        panic!("the replay emits its steps")
    };
    let regions: Vec<Arc<Region>> = items
        .iter()
        .filter_map(|v| match v {
            Value::Region(r) => Some(r.clone()),
            _ => None,
        })
        .collect();
    assert_eq!(regions.len(), 4, "the start and three steps");
    for (k, r) in regions.iter().enumerate() {
        let ours = d.shapes()[k].clone();
        assert!(ours.same_as(&Design::Plane(r.clone())), "step {k}");
    }
    let json = mgr::eval::replay::to_json(&d);
    assert!(json.contains("\"regions\"") && json.contains("\"pocket\""));
}

#[test]
fn mixed_designs_are_refused() {
    let src = format!(
        "{FIELD}\nrule ring: polygon([(0, 0), (1, 0), (1, 1), (0, 1)]) => polygon([(0, 0), (1, 0), (1, 1), (0, 1)]) + circle((0.5, 0.5), 0.5)\n\
         let a = derive(field, [mark, ring])\n"
    );
    let lines =
        format!("{FIELD}\nlet b = derive(polygon([(0, 0), (1, 0), (1, 1), (0, 1)]), [mark])\n");
    let mut seen = String::new();
    for src in [src, lines] {
        let o = run(&src);
        assert!(o.has_errors());
        assert!(
            o.diagnostics
                .iter()
                .any(|d| d.code == "mgr::rule::mixed-design"),
            "{}",
            rendered(&o)
        );
        seen.push_str(&rendered(&o));
    }
    insta::assert_snapshot!(seen);
}

#[test]
fn explore_derive_enumerates_plane_rules() {
    let dir = std::env::temp_dir().join(format!("mgr-plane-derive-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let program = dir.join("field.mgr");
    std::fs::write(&program, FIELD).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mgr"))
        .arg("explore")
        .arg(&program)
        .arg("--out")
        .arg(dir.join("out"))
        .args([
            "--derive", "--from", "field", "--rules", "mark", "--depth", "2",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json = std::fs::read_to_string(dir.join("out/language.json")).unwrap();
    assert!(json.contains("\"counts\": [1, 3, 8]"), "{json}");
    assert!(dir.join("out/designs/d2-0011.png").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}
