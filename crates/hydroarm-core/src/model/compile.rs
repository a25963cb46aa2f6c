//! The rules of a description (docs/model.md §2) and its compilation into a
//! [`Mechanism`]: names resolved to frames, bodies to mass properties. Each
//! broken rule is an [`Error::InvalidDescription`] that names the field, its
//! value and what it must satisfy. The checks that need the mechanism to
//! move (does each loop close over its stroke range?) run on the compiled
//! mechanism, in `crate::algorithms::build`.

use crate::prelude::*;
use crate::description::{mass_left_out, Body, Description, Inertia, Point2, Warning};
use crate::fixed::{MAX_COORDS, MAX_LINKS};
use crate::error::{Error, LoopRef, Name, Result, NAME_CAPACITY};
use crate::model::{Drive, FrameRef, Joint, MassProps, Mechanism, On, Tri};
use crate::planar::V2;


/// Largest magnitude of a length or coordinate, m: squares and the fourth
/// powers in Heron's product stay finite.
const MAX_LENGTH: f64 = 1e60;
/// Largest mass, kg, and largest moment of inertia, kg·m².
const MAX_MASS: f64 = 1e100;
/// Relative slack of the inertia tensor's triangle inequalities.
const INERTIA_RTOL: f64 = 1e-9;
/// Smallest ratio of a triangle's shorter fixed side to its longer one:
/// below it the closed form's rounding exceeds the triangle's width.
pub(crate) const MIN_SIDE_RATIO: f64 = 1e-6;

pub(crate) fn bad(field: impl Into<String>, value: impl core::fmt::Display, requirement: impl Into<String>) -> Error {
    Error::InvalidDescription { field: field.into(), value: value.to_string(), requirement: requirement.into() }
}

/// A number as a user reads it in an error: exponent form for very large
/// or very small magnitudes (1e300 rather than three hundred digits).
pub(crate) fn num(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e9).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}

fn fmt_point(p: &Point2) -> String {
    format!("[{}, {}]", num(p[0]), num(p[1]))
}

fn check_identifier(field: &str, name: &str) -> Result<()> {
    let ok = !name.is_empty()
        && name.len() <= NAME_CAPACITY - 16
        && name.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(bad(
            field,
            format!("{name:?}"),
            format!("must be an identifier: ASCII letters, digits and _, starting with a letter or _, at most {} characters", NAME_CAPACITY - 16),
        ))
    }
}

fn check_number(field: &str, v: f64, what: &str, ok: bool) -> Result<()> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(bad(field, num(v), what))
    }
}

fn check_length(field: &str, v: f64) -> Result<()> {
    check_number(field, v, "must be a finite length > 0 and < 1e60 (m)", v > 0.0 && v < MAX_LENGTH)
}

fn check_point(field: &str, p: &Point2) -> Result<V2> {
    if p.iter().all(|x| x.is_finite() && x.abs() < MAX_LENGTH) {
        Ok(V2::new(p[0], p[1]))
    } else {
        Err(bad(field, fmt_point(p), "coordinates must be finite and below 1e60 in magnitude (m)"))
    }
}

fn check_inertia(field: &str, i: &Inertia) -> Result<()> {
    let (zz, xx, yy, xy) = (i.zz, i.xx.unwrap_or(0.0), i.yy.unwrap_or(i.zz), i.xy);
    for (name, v) in [("zz", zz), ("xx", xx), ("yy", yy)] {
        check_number(&format!("{field}.{name}"), v, "must be finite, >= 0 and < 1e100 (kg m^2)", (0.0..MAX_MASS).contains(&v))?;
    }
    check_number(&format!("{field}.xy"), xy, "must be finite and < 1e100 in magnitude (kg m^2)", xy.abs() < MAX_MASS)?;
    // A real body's tensor is I = tr(S) 1 − S for the second-moment matrix
    // S = ∫ r rᵀ dm ⪰ 0; with no xz, yz products S is block-diagonal:
    // S_xx = (yy + zz − xx)/2, S_yy = (xx + zz − yy)/2, S_zz = (xx + yy − zz)/2
    // ≥ 0 and S_xy = xy (the tensor entry −∫xy dm is −S_xy: its square is
    // what counts), xy² ≤ S_xx S_yy.
    let tol = INERTIA_RTOL * (zz + xx + yy);
    let (sxx, syy, szz) = (0.5 * (yy + zz - xx), 0.5 * (xx + zz - yy), 0.5 * (xx + yy - zz));
    if sxx < -tol || syy < -tol || szz < -tol {
        return Err(bad(
            field,
            format!("{{ zz = {zz}, xx = {xx}, yy = {yy} }}"),
            "is not a rigid body's inertia: each of zz, xx, yy must be at most the sum of the other two (give xx and yy, or only zz for a body slender along x)",
        ));
    }
    if xy * xy > sxx.max(0.0) * syy.max(0.0) + tol * tol {
        return Err(bad(
            format!("{field}.xy"),
            xy,
            format!("is not a rigid body's product of inertia: xy^2 must be <= (yy + zz - xx)(xx + zz - yy)/4 = {}", sxx * syy),
        ));
    }
    Ok(())
}

/// Checks one body and returns its mass properties.
fn body_props(field: &str, b: &Body) -> Result<MassProps> {
    check_number(&format!("{field}.mass"), b.mass, "must be finite, >= 0 and < 1e100 (kg)", (0.0..MAX_MASS).contains(&b.mass))?;
    if let Some(len) = b.length {
        check_length(&format!("{field}.length"), len)?;
        if b.com.is_some() || b.inertia.is_some() {
            return Err(bad(
                format!("{field}.length"),
                len,
                "give either length (a slender rod) or com and inertia, not both",
            ));
        }
        if !(b.mass * len * len).is_finite() {
            return Err(bad(format!("{field}.mass"), b.mass, "is too large: m*length^2 overflows"));
        }
    } else {
        if let Some(c) = &b.com {
            check_point(&format!("{field}.com"), c)?;
        } else if b.mass > 0.0 {
            return Err(bad(format!("{field}.mass"), b.mass, "a body with mass needs length (a slender rod) or com"));
        }
        if let Some(i) = &b.inertia {
            check_inertia(&format!("{field}.inertia"), i)?;
        }
    }
    Ok(MassProps::from_body(b))
}

/// The names, in order, that a compiled arm hands out.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct Names {
    /// q's entries.
    pub coordinates: Vec<String>,
    /// Limits in event order: slew min/max (if slewing), each stroke's
    /// min/max, then each loop's dead point.
    pub limits: Vec<String>,
    /// Every named point with its frame and local coordinates.
    pub points: Vec<(String, FrameRef, V2)>,
    /// Loop names, link order.
    pub loops: Vec<String>,
    /// Link names.
    pub links: Vec<String>,
    /// Cylinder names.
    pub cylinders: Vec<String>,
    /// The pins of the loops (name, index into `points`), in the order of
    /// [`crate::Arm::pin_forces`]: per direct loop the rod's and the
    /// barrel's pin; per four-bar the coupler pin, the barrel's pin, the
    /// linkage pin and the rocker pivot.
    pub pins: Vec<(String, usize)>,
}

/// Resolves and checks a description; returns the mechanism (before the
/// stroke scans of `crate::algorithms::build`) and its names.
pub(crate) fn compile(d: &Description) -> Result<(Mechanism, Names)> {
    compile_checked(d).map_err(|e| explain(e, d))
}

fn compile_checked(d: &Description) -> Result<(Mechanism, Names)> {
    check_number("g", d.g, "must be in [0, 1e6] (m/s^2, acting along -h)", (0.0..=MAX_G).contains(&d.g))?;
    let m = d.dead_point_margin;
    check_number("dead_point_margin", m, "must be in [1e-9, 1)", (1e-9..1.0).contains(&m))?;
    let k = d.links.len();
    if !(1..=MAX_LINKS).contains(&k) {
        return Err(bad("links", format!("{k} links"), format!("an arm has 1 to {MAX_LINKS} links")));
    }

    let mut names = Names::default();
    // Coordinates.
    if let Some(s) = &d.slew {
        check_identifier("slew.name", &s.name)?;
        names.coordinates.push(s.name.clone());
    }
    let slew_limits = match &d.slew {
        None => (0.0, 0.0),
        Some(s) => {
            let lo = s.min.unwrap_or(f64::NEG_INFINITY);
            let hi = s.max.unwrap_or(f64::INFINITY);
            if let Some(v) = s.min {
                check_number("slew.min", v, "must be finite (rad); leave it out for no limit", true)?;
            }
            if let Some(v) = s.max {
                check_number("slew.max", v, "must be finite (rad); leave it out for no limit", true)?;
            }
            if lo >= hi {
                return Err(bad("slew.min", lo, format!("must be below slew.max = {hi}")));
            }
            (lo, hi)
        }
    };

    // Points, frame by frame: the base's, then each link's.
    let base_origin = check_point("base.origin", &d.base.origin)?;
    let add_point = |names: &mut Names, field: String, name: &str, frame: FrameRef, at: V2| -> Result<()> {
        check_identifier(&field, name)?;
        if names.points.iter().any(|(n, _, _)| n == name) {
            return Err(bad(field, name, "point names must be unique across the arm"));
        }
        if names.points.len() == crate::fixed::MAX_POINTS {
            let why = format!("an arm has at most {} named points (linkage pins included); this is one more", crate::fixed::MAX_POINTS);
            return Err(bad(field, name, why));
        }
        names.points.push((name.to_string(), frame, at));
        Ok(())
    };
    for (name, p) in &d.base.points {
        let at = check_point(&format!("base.points.{name}"), p)?;
        add_point(&mut names, format!("base.points.{name}"), name, FrameRef::Base, at)?;
    }
    for (i, l) in d.links.iter().enumerate() {
        check_identifier(&format!("links[{i}].name"), &l.name)?;
        if names.links.contains(&l.name) {
            return Err(bad(format!("links[{i}].name"), &l.name, "link names must be unique"));
        }
        names.links.push(l.name.clone());
        for (name, p) in &l.points {
            let at = check_point(&format!("links[{i}].points.{name}"), p)?;
            add_point(&mut names, format!("links[{i}].points.{name}"), name, FrameRef::Link(i + 1), at)?;
        }
        if let Some(lk) = &l.linkage {
            check_length(&format!("links[{i}].linkage.rocker_length"), lk.rocker_length)?;
            add_point(&mut names, format!("links[{i}].linkage.pin"), &lk.pin, FrameRef::Rocker(i + 1), V2::new(lk.rocker_length, 0.0))?;
        }
    }
    let frame_name = |f: FrameRef| match f {
        FrameRef::Base => "the base".to_string(),
        FrameRef::Link(j) => format!("link {:?}", d.links[j - 1].name),
        FrameRef::Rocker(j) => format!("the rocker of link {:?}", d.links[j - 1].name),
    };
    let known = |names: &Names, f: FrameRef| -> String {
        let v: Vec<&str> = names.points.iter().filter(|(_, fr, _)| *fr == f).map(|(n, _, _)| n.as_str()).collect();
        if v.is_empty() { "it has none".into() } else { format!("its points: {}", v.join(", ")) }
    };
    // A point by name that must sit on one of `frames`.
    let find = |names: &Names, field: String, name: &str, allowed: &[FrameRef], rule: &str| -> Result<(FrameRef, V2)> {
        match names.points.iter().find(|(n, _, _)| n == name) {
            Some((_, f, at)) if allowed.contains(f) => Ok((*f, *at)),
            Some((_, f, _)) => Err(bad(field, format!("{name:?}"), format!("{rule}; it is a point of {}", frame_name(*f)))),
            None => {
                let hint = allowed.first().map(|f| format!(" ({} has {})", frame_name(*f), known(names, *f))).unwrap_or_default();
                Err(bad(field, format!("{name:?}"), format!("{rule}; no point has that name{hint}")))
            }
        }
    };

    let base_body = {
        check_number("base.mass", d.base.mass, "must be finite, >= 0 and < 1e100 (kg)", (0.0..MAX_MASS).contains(&d.base.mass))?;
        let com = match &d.base.com {
            Some(c) => check_point("base.com", c)?,
            None if d.base.mass > 0.0 => return Err(bad("base.mass", d.base.mass, "a base with mass needs com")),
            None => V2::zeros(),
        };
        if let Some(i) = &d.base.inertia {
            check_inertia("base.inertia", i)?;
        }
        MassProps::with_inertia(d.base.mass, com, d.base.inertia.as_ref())
    };
    let base_slew_moment = {
        let rho = base_origin[0] + base_body.com[0];
        base_body.m * rho * rho + base_body.iyy
    };

    let mut joints = [Joint::NONE; MAX_LINKS];
    let mut coordinate_names = [Name::EMPTY; MAX_COORDS];
    if let Some(s) = &d.slew {
        coordinate_names[0] = Name::new(&s.name);
    }
    let mut tool = V2::zeros();
    for (i, l) in d.links.iter().enumerate() {
        let f = |s: &str| format!("links[{i}].{s}");
        let (this, parent) = (FrameRef::Link(i + 1), if i == 0 { FrameRef::Base } else { FrameRef::Link(i) });
        let earlier: Vec<FrameRef> = (0..=i).map(|j| if j == 0 { FrameRef::Base } else { FrameRef::Link(j) }).collect();
        let (_, pivot) = find(&names, f("pivot"), &l.pivot, &[parent], "must name a point of the previous link (the base for the first link)")?;
        let mut body = body_props(&format!("links[{i}]"), &l.body())?;

        let c = &l.cylinder;
        check_identifier(&f("cylinder.name"), &c.name)?;
        if names.cylinders.contains(&c.name) {
            return Err(bad(f("cylinder.name"), &c.name, "cylinder names must be unique"));
        }
        names.cylinders.push(c.name.clone());
        let coord = l.coordinate_name().to_string();
        check_identifier(&f("cylinder.coordinate"), &coord)?;
        if names.coordinates.contains(&coord) {
            return Err(bad(f("cylinder.coordinate"), &coord, "coordinate names must be unique (the slew's included)"));
        }
        let loop_name = l.loop_name().to_string();
        check_identifier(&f("cylinder.loop"), &loop_name)?;
        if names.loops.contains(&loop_name) {
            return Err(bad(f("cylinder.loop"), &loop_name, "loop names must be unique"));
        }
        let (p_frame, p) = find(&names, f("cylinder.from"), &c.from, &earlier, "the barrel's pin must be a point of the previous link or of a link before it")?;
        // `earlier` admits only the base and links.
        let p_link = match p_frame {
            FrameRef::Link(j) => j,
            _ => 0,
        };
        check_length(&f("cylinder.closed_length"), c.closed_length)?;
        let [lo, hi] = c.stroke;
        check_number(&f("cylinder.stroke[0]"), lo, "must be finite (m)", lo.abs() < MAX_LENGTH)?;
        check_number(&f("cylinder.stroke[1]"), hi, "must be finite (m)", hi.abs() < MAX_LENGTH)?;
        if lo >= hi {
            return Err(bad(f("cylinder.stroke"), format!("[{lo}, {hi}]"), "must be [min, max] with min < max (m)"));
        }
        if c.closed_length + lo <= 0.0 {
            return Err(bad(
                f("cylinder.stroke[0]"),
                lo,
                format!("must be > -closed_length = {} (the pin-to-pin length closed_length + stroke must stay > 0)", -c.closed_length),
            ));
        }
        let barrel = body_props(&f("cylinder.barrel"), &c.barrel)?;
        let rod = body_props(&f("cylinder.rod"), &c.rod)?;
        // A slender barrel or rod must fit the travel: neither longer than
        // the shortest pin-to-pin length (it would stick out past the other
        // pin), and together at least the longest (or the rod would leave
        // the barrel).
        let (lmin, lmax) = (c.closed_length + lo, c.closed_length + hi);
        for (part, b) in [("barrel", &c.barrel), ("rod", &c.rod)] {
            if let Some(len) = b.length
                && len > lmin * (1.0 + 1e-12)
            {
                return Err(bad(
                    f(&format!("cylinder.{part}.length")),
                    len,
                    format!("must be <= the shortest pin-to-pin length closed_length + stroke[0] = {lmin} m"),
                ));
            }
        }
        // Told as a stroke too long for the cylinder: a stroke range (or a
        // closed length) copied from a bigger cylinder is the likelier slip
        // than a barrel and rod both too short. The field stays the rod's
        // (the flat parameters name it l4, l7), the message starts with the
        // stroke.
        if let (Some(lb), Some(lr)) = (c.barrel.length, c.rod.length)
            && lb + lr < lmax * (1.0 - 1e-12)
        {
            return Err(bad(
                f("cylinder.rod.length"),
                num(lr),
                format!(
                    "the stroke range is likely too long for this cylinder: the longest pin-to-pin length closed_length + stroke[1] = {} + {} = {} m \
                     must be <= barrel length + rod length = {} + {} = {} m, else the rod leaves the barrel: shorten cylinder.stroke (or closed_length), \
                     or lengthen cylinder.barrel.length or cylinder.rod.length",
                    num(c.closed_length),
                    num(hi),
                    num(lmax),
                    num(lb),
                    num(lr),
                    num(lb + lr)
                ),
            ));
        }

        let side = |field: String, s: Option<crate::description::Side>| s.map(|s| s.sign()).ok_or_else(|| bad(field, "(missing)", "a direct-drive cylinder needs mode = \"left\" or \"right\""));
        let drive = match &l.linkage {
            None => {
                let (_, x) = find(&names, f("cylinder.to"), &c.to, &[this], "the rod's pin must be a point of this link (or the linkage pin, for a four-bar)")?;
                let sigma = side(f("cylinder.mode"), c.mode)?;
                check_triangle([&f("cylinder.to"), &f("cylinder.from"), &f("cylinder")], pivot, p_frame == parent, p, x)?;
                Drive::Direct(Tri::new(pivot, On::Link(p_link), p, x, sigma, i))
            }
            Some(lk) => {
                let g = |s: &str| format!("links[{i}].linkage.{s}");
                check_identifier(&g("name"), &lk.name)?;
                if c.mode.is_some() {
                    return Err(bad(f("cylinder.mode"), "(set)", "a cylinder that drives a linkage takes its modes from the linkage (rocker_mode, coupler_mode)"));
                }
                if c.to != lk.pin {
                    return Err(bad(f("cylinder.to"), format!("{:?}", c.to), format!("must be the linkage pin {:?}", lk.pin)));
                }
                let (_, jp) = find(&names, g("rocker_pivot"), &lk.rocker_pivot, &[parent], "the rocker's pivot must be a point of the previous link")?;
                let (_, kp) = find(&names, g("coupler_pin"), &lk.coupler_pin, &[this], "the coupler's pin must be a point of this link")?;
                check_length(&g("coupler_length"), lk.coupler_length)?;
                let h = V2::new(lk.rocker_length, 0.0);
                check_triangle([&g("rocker_length"), &f("cylinder.from"), &g("rocker_pivot")], jp, p_frame == parent, p, h)?;
                if kp.norm() == 0.0 {
                    return Err(bad(g("coupler_pin"), format!("{:?}", lk.coupler_pin), "must not be at the link's pivot"));
                }
                if (jp - pivot).norm() == 0.0 {
                    return Err(bad(g("rocker_pivot"), format!("{:?}", lk.rocker_pivot), "must not be at the joint's pivot"));
                }
                let rocker_body = body_props(&g("rocker"), &lk.rocker)?;
                let coupler_body = body_props(&g("coupler"), &lk.coupler)?;
                Drive::FourBar {
                    rocker: Tri::new(jp, On::Link(p_link), p, h, lk.rocker_mode.sign(), i),
                    coupler: Tri::new(pivot, On::Rocker, h, kp, lk.coupler_mode.sign(), i),
                    coupler_len: lk.coupler_length,
                    rocker_body,
                    coupler_body,
                    domain: (lo, hi),
                }
            }
        };
        if i + 1 == k {
            let (_, t) = find(&names, "tool".into(), &d.tool, &[this], "must name a point of the last link")?;
            tool = t;
            let p = &d.payload;
            check_number("payload.mass", p.mass, "must be finite, >= 0 and < 1e100 (kg)", (0.0..MAX_MASS).contains(&p.mass))?;
            if let Some(inertia) = &p.inertia {
                check_inertia("payload.inertia", inertia)?;
            }
            body = body.merged(&MassProps::with_inertia(p.mass, V2::zeros(), p.inertia.as_ref()), t);
        }
        let number = i + 1;
        coordinate_names[number - 1 + d.slew.is_some() as usize] = Name::new(&coord);
        names.coordinates.push(coord.clone());
        names.loops.push(loop_name.clone());
        joints[i] = Joint {
            body,
            drive,
            p_link,
            p,
            l0: c.closed_length,
            stroke: (lo, hi),
            barrel,
            rod,
            loop_ref: LoopRef { number, name: Name::new(&loop_name) },
            coordinate: Name::new(&coord),
        };
    }

    for l in &d.links {
        let list: Vec<&str> = match &l.linkage {
            None => vec![&l.cylinder.to, &l.cylinder.from],
            Some(lk) => vec![&lk.coupler_pin, &l.cylinder.from, &lk.pin, &lk.rocker_pivot],
        };
        for p in list {
            let i = names.points.iter().position(|(n, _, _)| n == p).unwrap_or(0);
            names.pins.push((p.to_string(), i));
        }
    }
    if let Some(s) = &d.slew {
        names.limits.push(format!("{}_min", s.name));
        names.limits.push(format!("{}_max", s.name));
    }
    for c in names.coordinates.iter().skip(d.slew.is_some() as usize) {
        names.limits.push(format!("{c}_min"));
        names.limits.push(format!("{c}_max"));
    }
    for l in &names.loops {
        names.limits.push(format!("{l}_dead_point"));
    }

    let mech = Mechanism {
        k,
        slew: d.slew.is_some(),
        slew_limits,
        g: d.g,
        margin: d.dead_point_margin,
        base_origin,
        base_body,
        base_slew_moment,
        joints,
        tool,
        coordinate_names,
        local: false,
    };
    let mech = Mechanism { local: crate::model::is_local(&mech), ..mech };
    Ok((mech, names))
}

/// The largest g accepted (m/s²): 10⁵ times the Earth's, far beyond any
/// use, and far from overflowing the weights.
pub const MAX_G: f64 = 1e6;

/// The fixed sides of a triangle (fields: the moving pin's, the fixed
/// pin's, the triangle's): the moving pin off the pivot, and, where
/// the fixed pin is on the pivot's own link, that pin off the pivot and the
/// two sides within [`MIN_SIDE_RATIO`] of each other.
fn check_triangle([to, from, field]: [&str; 3], pivot: V2, same_link: bool, p: V2, x: V2) -> Result<()> {
    let a = x.norm();
    if a == 0.0 {
        return Err(bad(to, "(at the pivot)", "the moving pin must not be at the pivot it turns about"));
    }
    if same_link {
        let b = (p - pivot).norm();
        if b == 0.0 {
            return Err(bad(from, "(at the pivot)", "the barrel's pin must not be at the pivot"));
        }
        if a.min(b) < MIN_SIDE_RATIO * a.max(b) {
            return Err(bad(
                field,
                format!("sides {a} and {b} m"),
                "the triangle's two fixed sides (pivot to each pin) must be within a factor 1e6 of each other",
            ));
        }
    }
    Ok(())
}

/// Lengths above this, m, are far beyond any hydraulic arm (the largest
/// cranes reach some 30 m): a description with one most likely has its
/// lengths in millimetres.
pub const MAX_PLAUSIBLE_LENGTH: f64 = 100.0;

/// How a link is named in messages: `links[0] (boom)`, the index of the
/// file's list and the link's own name (docs/model.md counts the base as
/// link 0, so `links[0]` is link 1).
pub(crate) fn link_label(d: &Description, i: usize) -> String {
    match d.links.get(i) {
        Some(l) if !l.name.is_empty() => format!("links[{i}] ({})", l.name),
        _ => format!("links[{i}]"),
    }
}

/// Every length of a description with its field: points, origins and
/// centres of mass (each coordinate), slender-rod lengths, closed lengths,
/// stroke ends, rocker and coupler lengths, m.
fn lengths(d: &Description) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = Vec::new();
    let point = |out: &mut Vec<(String, f64)>, field: String, p: &Point2| {
        for v in p {
            out.push((field.clone(), *v));
        }
    };
    point(&mut out, "base.origin".into(), &d.base.origin);
    if let Some(c) = &d.base.com {
        point(&mut out, "base.com".into(), c);
    }
    for (n, p) in &d.base.points {
        point(&mut out, format!("base.points.{n}"), p);
    }
    let body = |out: &mut Vec<(String, f64)>, field: String, b: &Body| {
        if let Some(len) = b.length {
            out.push((format!("{field}.length"), len));
        }
        if let Some(c) = &b.com {
            for v in c {
                out.push((format!("{field}.com"), *v));
            }
        }
    };
    for (i, l) in d.links.iter().enumerate() {
        let f = |s: &str| format!("links[{i}].{s}");
        body(&mut out, format!("links[{i}]"), &l.body());
        for (n, p) in &l.points {
            point(&mut out, f(&format!("points.{n}")), p);
        }
        let c = &l.cylinder;
        out.push((f("cylinder.closed_length"), c.closed_length));
        out.push((f("cylinder.stroke[0]"), c.stroke[0]));
        out.push((f("cylinder.stroke[1]"), c.stroke[1]));
        body(&mut out, f("cylinder.barrel"), &c.barrel);
        body(&mut out, f("cylinder.rod"), &c.rod);
        if let Some(lk) = &l.linkage {
            out.push((f("linkage.rocker_length"), lk.rocker_length));
            out.push((f("linkage.coupler_length"), lk.coupler_length));
            body(&mut out, f("linkage.rocker"), &lk.rocker);
            body(&mut out, f("linkage.coupler"), &lk.coupler);
        }
    }
    out
}

/// The length that suggests the description is in millimetres, if one
/// does: the largest, where it exceeds [`MAX_PLAUSIBLE_LENGTH`] (an arm far
/// larger than any hydraulic arm), or exceeds 10 m while some 1000 times
/// the description's median length (one length in mm among lengths in m).
pub(crate) fn millimetre_length(d: &Description) -> Option<(String, f64)> {
    let all = lengths(d);
    let (field, v) = all.iter().filter(|(_, v)| v.is_finite()).max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?.clone();
    let mut mags: Vec<f64> = all.iter().map(|(_, v)| v.abs()).filter(|v| v.is_finite() && *v > 0.0).collect();
    mags.sort_by(f64::total_cmp);
    let median = mags.get(mags.len() / 2).copied().unwrap_or(0.0);
    let big = v.abs() > MAX_PLAUSIBLE_LENGTH || (v.abs() > 10.0 && v.abs() > 300.0 * median);
    big.then_some((field, v))
}

fn millimetre_words(field: &str, v: f64) -> String {
    format!("lengths look like millimetres; descriptions are in metres ({field} = {} m; a hydraulic arm is a few metres long)", num(v))
}

/// A description error told in the user's words: the link's name next to
/// its index (`links[0] (boom)`), and, where the lengths look like
/// millimetres, that first (it is the likely cause of a loop that cannot
/// close or a rod that leaves its barrel).
pub(crate) fn explain(e: Error, d: &Description) -> Error {
    match e {
        Error::InvalidDescription { field, value, mut requirement } => {
            if let Some((f, v)) = millimetre_length(d)
                && !requirement.contains("millimetres")
            {
                requirement = format!("{}; otherwise: {requirement}", millimetre_words(&f, v));
            }
            if let Some(rest) = field.strip_prefix("links[")
                && let Some((index, _)) = rest.split_once(']')
                && let Ok(i) = index.parse::<usize>()
                && i < d.links.len()
            {
                let label = link_label(d, i);
                if !requirement.contains(&label) {
                    requirement = format!("{requirement} [{label}: link {} counting the base as link 0]", i + 1);
                }
            }
            Error::InvalidDescription { field, value, requirement }
        }
        e => e,
    }
}

/// The warnings of an arm built from `d`: the link named in each one that
/// is about a link (as in [`explain`]), then the description's own
/// ([`warnings`]).
pub(crate) fn finish_warnings(d: &Description, ws: &mut Vec<Warning>) {
    for w in ws.iter_mut() {
        if let Some(rest) = w.field.strip_prefix("links[")
            && let Some((index, _)) = rest.split_once(']')
            && let Ok(i) = index.parse::<usize>()
            && i < d.links.len()
        {
            let label = link_label(d, i);
            if !w.message.contains(&label) {
                w.message = format!("{} [{label}: link {} counting the base as link 0]", w.message, i + 1);
            }
        }
    }
    ws.extend(warnings(d));
}

/// What a valid description may still get wrong, found at load time
/// (docs/model.md §2.5): a body given a length, centre of mass or inertia
/// but no mass (it loads as massless; `mass = 0` written says that is
/// meant), and lengths that look like millimetres.
pub(crate) fn warnings(d: &Description) -> Vec<Warning> {
    let mut out = Vec::new();
    let mut massless = |field: String, who: String, mass: f64, length: Option<f64>, com: bool, inertia: bool| {
        if !mass_left_out(mass) {
            return;
        }
        let given: Vec<&str> = [(length.is_some(), "length"), (com, "com"), (inertia, "inertia")].into_iter().filter(|(g, _)| *g).map(|(_, n)| n).collect();
        if given.is_empty() {
            return;
        }
        out.push(Warning {
            field: format!("{field}.mass"),
            message: format!(
                "{who} gives {} but no mass: it loads as massless (write mass = 0 if that is meant)",
                given.join(" and ")
            ),
        });
    };
    massless("base".into(), "base".into(), d.base.mass, None, d.base.com.is_some(), d.base.inertia.is_some());
    for (i, l) in d.links.iter().enumerate() {
        let label = link_label(d, i);
        massless(format!("links[{i}]"), label.clone(), l.mass, l.length, l.com.is_some(), l.inertia.is_some());
        let mut part = |field: &str, b: &Body| {
            massless(format!("links[{i}].{field}"), format!("{label}.{field}"), b.mass, b.length, b.com.is_some(), b.inertia.is_some());
        };
        part("cylinder.barrel", &l.cylinder.barrel);
        part("cylinder.rod", &l.cylinder.rod);
        if let Some(lk) = &l.linkage {
            part("linkage.rocker", &lk.rocker);
            part("linkage.coupler", &lk.coupler);
        }
    }
    if let Some((field, v)) = millimetre_length(d) {
        out.push(Warning { field, message: millimetre_words("this length", v) });
    }
    out
}
