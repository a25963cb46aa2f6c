//! What a description error or warning tells its reader (docs/model.md
//! §2.5): the field and the link's own name, the likely culprit first
//! (a stroke too long for its cylinder, lengths in millimetres), and a
//! warning for a body given geometry but no mass.

use hydroarm::{Arm, Description, Error};

/// The crane preset's file with `from` replaced by `to` (exactly once).
fn crane_with(from: &str, to: &str) -> String {
    let text = hydroarm::presets::text("patu-655-crane").expect("a shipped preset");
    assert_eq!(text.matches(from).count(), 1, "{from:?} must occur once in the crane's file");
    text.replacen(from, to, 1)
}

fn build(text: &str) -> hydroarm::Result<Arm> {
    Arm::from_description(Description::from_toml_str(text)?)
}

/// The (field, requirement) of an InvalidDescription, else a failure.
fn refused(text: &str) -> (String, String) {
    match build(text) {
        Err(Error::InvalidDescription { field, requirement, .. }) => (field, requirement),
        Err(e) => panic!("expected an InvalidDescription, got {e}"),
        Ok(_) => panic!("expected an error, the arm built"),
    }
}

/// Holding force of the lift cylinder at mid-stroke, slew 0, N.
fn lift_hold(arm: &Arm) -> f64 {
    let q = [0.0, 0.2675, 0.39];
    arm.gravity(&q).expect("a state inside the crane's travel")[1]
}

#[test]
fn a_link_with_geometry_and_no_mass_warns_naming_the_field() {
    let shipped = build(hydroarm::presets::text("patu-655-crane").unwrap()).unwrap();
    assert!(shipped.warnings().is_empty(), "{:?}", shipped.warnings());
    let arm = build(&crane_with("mass = 124.565967\n", "")).unwrap();
    let w: Vec<String> = arm.warnings().iter().map(|w| w.to_string()).collect();
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(arm.warnings()[0].field, "links[0].mass");
    assert!(w[0].contains("links[0] (lift_boom)") && w[0].contains("com and inertia") && w[0].contains("mass = 0"), "{}", w[0]);
    // The mass is what it loads as: the holding force drops by the boom's
    // weight moment, as the warning says.
    assert!(lift_hold(&arm) < 0.9 * lift_hold(&shipped), "{} vs {}", lift_hold(&arm), lift_hold(&shipped));
    // Written as 0 it is meant: no warning, the same arm as left out.
    let meant = build(&crane_with("mass = 124.565967\n", "mass = 0\n")).unwrap();
    assert!(meant.warnings().is_empty(), "{:?}", meant.warnings());
    assert_eq!(lift_hold(&meant), lift_hold(&arm));
    // ... and stays meant through a TOML and a JSON round trip.
    let toml = meant.description().to_toml_string().unwrap();
    assert!(build(&toml).unwrap().warnings().is_empty(), "{toml}");
    let json = meant.description().to_json_string().unwrap();
    let back = Arm::from_description(Description::from_json_str(&json).unwrap()).unwrap();
    assert!(back.warnings().is_empty(), "{json}");
}

#[test]
fn a_cylinder_body_without_mass_warns_too() {
    let arm = build(&crane_with("barrel = { mass = 20.0, length = 0.75 }", "barrel = { length = 0.75 }")).unwrap();
    let fields: Vec<&str> = arm.warnings().iter().map(|w| w.field.as_str()).collect();
    assert_eq!(fields, ["links[0].cylinder.barrel.mass"]);
    assert!(arm.warnings()[0].message.contains("links[0] (lift_boom).cylinder.barrel gives length"), "{}", arm.warnings()[0]);
}

#[test]
fn a_stroke_too_long_for_barrel_and_rod_blames_the_stroke() {
    let (field, req) = refused(&crane_with("stroke = [0.0, 0.535]", "stroke = [0.0, 2.5]"));
    // The field where the rule is checked (the flat parameters' l4, l7) ...
    assert_eq!(field, "links[0].cylinder.rod.length");
    // ... the message: the stroke first, the rule in the order of the
    // culprit (stroke and closed length, then what they must fit).
    let rule = "the stroke range is likely too long for this cylinder: the longest pin-to-pin length closed_length + stroke[1] = 0.82 + 2.5 = 3.32 m must be <= barrel length + rod length = 0.75 + 0.7 = 1.45 m";
    assert!(req.starts_with(rule), "{req}");
    assert!(req.contains("shorten cylinder.stroke (or closed_length)"), "{req}");
    assert!(req.contains("links[0] (lift_boom)"), "{req}");
}

#[test]
fn lengths_in_millimetres_are_called_so() {
    // A closed length in mm: the rod cannot fill 820 m.
    let (field, req) = refused(&crane_with("closed_length = 0.820", "closed_length = 820"));
    assert_eq!(field, "links[0].cylinder.rod.length");
    assert!(req.starts_with("lengths look like millimetres; descriptions are in metres (links[0].cylinder.closed_length = 820 m"), "{req}");
    // A pin in mm: the loop cannot close (an error of the stroke scan).
    let (field, req) = refused(&crane_with("A1 = [0.303659, -0.101612]", "A1 = [303.659, -101.612]"));
    assert_eq!(field, "links[0].cylinder.stroke");
    assert!(req.starts_with("lengths look like millimetres; descriptions are in metres (links[0].points.A1 = 303.659 m"), "{req}");
    assert!(req.contains("cannot close"), "{req}");
    assert!(req.ends_with("[links[0] (lift_boom): link 1 counting the base as link 0]"), "{req}");
}

#[test]
fn a_whole_arm_in_millimetres_that_builds_is_warned_about() {
    // The paper's arm scaled by 1000 (lengths only) still closes.
    let mut d = Arm::preset("my-hoan-2019").unwrap().description().clone();
    let s = 1000.0;
    d.base.origin = d.base.origin.map(|v| v * s);
    d.base.com = d.base.com.map(|c| c.map(|v| v * s));
    d.base.points.values_mut().for_each(|p| *p = p.map(|v| v * s));
    for l in &mut d.links {
        l.length = l.length.map(|v| v * s);
        l.points.values_mut().for_each(|p| *p = p.map(|v| v * s));
        let c = &mut l.cylinder;
        c.closed_length *= s;
        c.stroke = c.stroke.map(|v| v * s);
        c.barrel.length = c.barrel.length.map(|v| v * s);
        c.rod.length = c.rod.length.map(|v| v * s);
    }
    let arm = Arm::from_description(d).unwrap();
    let mm: Vec<String> = arm.warnings().iter().filter(|w| w.message.contains("millimetres")).map(|w| w.to_string()).collect();
    assert_eq!(mm.len(), 1, "{:?}", arm.warnings());
    assert!(mm[0].contains("descriptions are in metres"), "{}", mm[0]);
    // The stroke scan's warning (the paper's loop 1) names the link too.
    let paper = Arm::preset("my-hoan-2019").unwrap();
    assert_eq!(paper.warnings().len(), 1);
    assert!(paper.warnings()[0].message.ends_with("[links[0] (boom): link 1 counting the base as link 0]"), "{}", paper.warnings()[0]);
    // The shipped arms, a few metres long, are not.
    for name in hydroarm::presets::NAMES {
        let arm = Arm::preset(name).unwrap();
        assert!(arm.warnings().iter().all(|w| !w.message.contains("millimetres")), "{name}: {:?}", arm.warnings());
    }
}

#[test]
fn every_link_error_names_the_link() {
    // From the rules of the description (the stroke scan's errors, which
    // name the link too, are in lengths_in_millimetres_are_called_so).
    let bad_pivot = crane_with("pivot = \"J1\"", "pivot = \"nowhere\"");
    let (_, req) = refused(&bad_pivot);
    assert!(req.ends_with("[links[0] (lift_boom): link 1 counting the base as link 0]"), "{req}");
    // The second link: a tilt cylinder far shorter than its barrel.
    let (field, req) = refused(&crane_with("closed_length = 1.050", "closed_length = 0.05"));
    assert!(field.starts_with("links[1]"), "{field}");
    assert!(req.contains("[links[1] (tilt_boom): link 2 counting the base as link 0]"), "{req}");
    // The message is the one Display shows.
    let e = build(&bad_pivot).unwrap_err().to_string();
    assert!(e.starts_with("links[0].pivot = \"nowhere\" is invalid: "), "{e}");
    assert!(e.contains("(lift_boom)"), "{e}");
}

/// A description given as JSON (a Python dict goes this way) names the
/// path of the field a parse error is at, not only its line and column.
#[test]
fn a_json_parse_error_names_the_field_path() {
    let arm = Arm::preset("compact-excavator").unwrap();
    let json = arm.description().to_json_string().unwrap();
    for (from, to, path) in [
        ("\"mode\": \"left\"", "\"mode\": \"sideways\"", "links[0].cylinder.mode"),
        ("\"bore\": 0.075", "\"bore\": \"wide\"", "links[1].cylinder.hydraulics.bore"),
        ("\"rocker_length\": 0.24", "\"rocker_lenght\": 0.24", "links[2].linkage"),
    ] {
        assert_eq!(json.matches(from).count(), 1, "{from}");
        let err = Description::from_json_str(&json.replacen(from, to, 1)).unwrap_err();
        assert!(matches!(err, Error::ParameterFile(_)), "{err}");
        assert!(err.to_string().contains(path), "{path}: {err}");
    }
    // Text after the description is still refused.
    assert!(Description::from_json_str(&format!("{json} x")).is_err());
    assert!(Description::from_json_str(&json).is_ok());
}
