//! Byte-decoded inputs for hydroarm's public API, shared by the libFuzzer
//! target (`fuzz_targets/core.rs`) and the stable soak runner
//! (`src/bin/soak.rs`).
//!
//! [`exercise`] decodes an input into an arm and a sequence of calls on it.
//! The arm is one of:
//!
//! - a preset (built once per process);
//! - the paper's flat [`Params`], edited field by field;
//! - a structurally valid random description ([`describe::random`]: 1 to 6
//!   links, direct drives and four-bars, barrel pins on earlier links,
//!   optional slew, payload), some with fuzzed numbers;
//! - a malformed description ([`describe::mutate`]): NaN, infinite, huge,
//!   subnormal, zero or negative numbers, references to unknown points or
//!   points of the wrong link, empty, invalid and duplicate names, no or
//!   too many links, a removed or added linkage, a missing or surplus
//!   mode, impossible bodies, too many points;
//! - malformed TOML or JSON text ([`describe::text`]): values replaced,
//!   fields missing, keys duplicated, lines inserted, text cut short, raw
//!   bytes; a description or flat parameters;
//!
//! or no arm, for the bare integrator. The calls (1 to 3) take decoded
//! arguments — states inside, near, on and outside the limits and the
//! assembly domains, NaN, ±inf, huge and subnormal entries, vectors of the
//! wrong length: closure, rates, points, kinematics, Jacobians, IK with and
//! without pitch, `ik_near`, `ik_path`, inverse and forward dynamics, M̄,
//! C̄q̇, Ḡ, energy, λ, pin forces, the check route, `closure_newton`, a short
//! simulation with a small step budget and decoded force law and options,
//! the integrator directly, and `with_payload`.
//!
//! It panics where the library's contract is broken, so that the fuzzer
//! (or the soak runner) reports the input:
//!
//! - no call panics (a panic inside the library propagates as one);
//! - every `Ok` result is finite; a simulation's output is finite and well
//!   formed, and its status names what ended it;
//! - every `Err` displays (without panicking, as non-empty text);
//! - a description that does not build fails with
//!   [`Error::InvalidDescription`] whose `field` names a field of that
//!   description ([`describe::names_a_field`]); flat parameters that do
//!   not build fail with a parameter error naming a parameter;
//! - an arm that builds is self-consistent (name lists of the right
//!   lengths, finite assembly domains and stroke limits) and its
//!   description saves and loads back unchanged, in TOML and JSON;
//! - IK solutions put the tool on the target, within the limits.
//!
//! The runtime per input is bounded by the decoder (short simulations,
//! small step and iteration budgets); the soak runner measures it.
//!
//! Functions with a known bug not yet fixed may be exempted from one
//! check, in [`KNOWN`], unless the `strict` feature is on.

pub mod bytes;
pub mod describe;

use bytes::Bytes;
use hydroarm::description::{Description, Inertia, Payload};
use hydroarm::integrate::{solve_ivp, Atol, Dopri5, Event, Ivp, Options};
use hydroarm::nalgebra::SVector;
use hydroarm::simulate::{SimOptions, SimStatus};
use hydroarm::{Arm, Coords, Error, Params, Vector3};
use std::sync::OnceLock;

/// Checks exempted for a known bug, by name (see docs/testing.md §2):
/// none open. A newly found one goes here, behind `cfg(not(feature =
/// "strict"))`, until its fix lands.
#[cfg(not(feature = "strict"))]
pub const KNOWN: &[&str] = &[];
/// With `strict`, no exemption.
#[cfg(feature = "strict")]
pub const KNOWN: &[&str] = &[];

thread_local! {
    static LAST_ARM: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
}

/// The arm (or arm file) of the last input this thread ran: a preset's
/// name, or the description as TOML, or the text of an arm file; for the
/// soak runner to print with a failure.
pub fn last_arm() -> String {
    LAST_ARM.with(|a| a.borrow().clone())
}

fn set_last_arm(s: String) {
    LAST_ARM.with(|a| *a.borrow_mut() = s);
}

fn toml_of(d: &Description) -> String {
    d.to_toml_string().unwrap_or_else(|_| format!("{d:?}"))
}

fn known(what: &str) -> bool {
    KNOWN.contains(&what)
}

/// Whether a field that names no field of its input has a known bug.
fn field_exempt(field: &str) -> bool {
    known(&format!("field {field}"))
        || (field.ends_with(".hydraulics.") && known("field hydraulics."))
        || ((field.ends_with(".linkage.rocker_pivot.from") || field.ends_with(".linkage.rocker_pivot.to")) && known("field rocker_pivot.from"))
}

/// Where an input's arm came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Route {
    /// A preset.
    Preset,
    /// A random description from a pool built once per process.
    Pooled,
    /// The paper's flat parameters, edited.
    Params,
    /// A structurally valid random description.
    Random,
    /// A malformed description.
    Malformed,
    /// Malformed TOML/JSON text.
    Text,
    /// No arm: the integrator alone.
    Integrator,
}

impl Route {
    /// Every route, in the order of [`Route::index`].
    pub const ALL: [Route; 7] = [Route::Preset, Route::Pooled, Route::Random, Route::Params, Route::Malformed, Route::Text, Route::Integrator];

    /// Its position in [`Route::ALL`].
    pub fn index(self) -> usize {
        Route::ALL.iter().position(|r| *r == self).unwrap_or(0)
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Route::Preset => "preset",
            Route::Pooled => "pooled random",
            Route::Params => "flat params",
            Route::Random => "random description",
            Route::Malformed => "malformed description",
            Route::Text => "malformed text",
            Route::Integrator => "integrator only",
        }
    }
}

/// What one input did, for the soak runner's counts.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// Where its arm came from.
    pub route: Route,
    /// Whether an arm was built (None: none was asked for).
    pub built: Option<bool>,
    /// The arm's number of links, if built.
    pub links: usize,
    /// Calls that returned `Ok`.
    pub ok: u32,
    /// Calls that returned `Err`.
    pub err: u32,
}

// ---------------------------------------------------------------------
// Finite results.

// One definition with the property tests of tests/rust.
#[path = "../../tests/rust/finite.rs"]
mod finite;
pub use finite::Finite;

/// Counts `r`; panics if it is `Ok` with a non-finite number, or an `Err`
/// that does not display or that is a description error (only building
/// an arm raises those). Returns `r`.
fn check_val<T: Finite + std::fmt::Debug>(out: &mut Outcome, what: &str, r: hydroarm::Result<T>) -> hydroarm::Result<T> {
    match &r {
        Ok(v) => {
            out.ok += 1;
            if !v.finite() && !known(what) {
                panic!("{what} returned Ok with a non-finite number: {v:?}");
            }
        }
        Err(e) => {
            out.err += 1;
            check_error(what, e);
        }
    }
    r
}

/// An error displays as non-empty text; only arm building raises
/// description errors.
fn check_error(what: &str, e: &Error) {
    let text = e.to_string();
    assert!(!text.trim().is_empty(), "{what}: an error displays as empty text: {e:?}");
    let _ = format!("{e:?}");
    if let Error::InvalidDescription { .. } = e {
        panic!("{what} returned a description error: {e}");
    }
}

/// An arm built from `d` (or refused): a refusal must be a description
/// error naming a field of `d`.
fn check_build(what: &str, d: &Description, r: &hydroarm::Result<Arm>) {
    if let Err(e) = r {
        let text = e.to_string();
        assert!(!text.trim().is_empty(), "{what}: an error displays as empty text: {e:?}");
        match e {
            Error::InvalidDescription { field, .. } => {
                if !describe::names_a_field(d, field) && !field_exempt(field) {
                    panic!("{what}: the error names no field of the description: {e}\ndescription: {d:?}");
                }
            }
            _ if known(&format!("build {}", error_kind(e))) => {}
            _ => panic!("{what}: building refused with a non-description error: {e}\ndescription: {d:?}"),
        }
    }
}

/// The error's variant, for [`KNOWN`].
fn error_kind(e: &Error) -> &'static str {
    match e {
        Error::InvalidParameter { .. } => "InvalidParameter",
        Error::InconsistentParameters { .. } => "InconsistentParameters",
        Error::ParameterFile(_) => "ParameterFile",
        Error::NonFinite { .. } => "NonFinite",
        Error::OutOfAssembly { .. } => "OutOfAssembly",
        Error::DeadPoint { .. } => "DeadPoint",
        Error::WrongLength { .. } => "WrongLength",
        Error::InvalidDescription { .. } => "InvalidDescription",
        Error::Unreachable { .. } => "Unreachable",
        Error::NotConverged { .. } => "NotConverged",
        Error::NotPositiveDefinite { .. } => "NotPositiveDefinite",
        Error::NonFiniteResult { .. } => "NonFiniteResult",
        Error::InvalidOption { .. } => "InvalidOption",
        _ => "other",
    }
}

/// The checks on an arm that built: name lists of the arm's sizes, finite
/// limits and domains, and its description saved and loaded back
/// unchanged.
fn check_arm(arm: &Arm, round_trip: bool) {
    let (n, k) = (arm.n(), arm.links());
    assert!((1..=hydroarm::MAX_LINKS).contains(&k), "an arm with {k} links");
    assert_eq!(n, k + arm.slews() as usize);
    assert_eq!(arm.coordinate_names().len(), n);
    assert_eq!(arm.limit_names().len(), 2 * n + k);
    assert_eq!(arm.loop_names().len(), k);
    assert_eq!(arm.link_names().len(), k);
    assert_eq!(arm.cylinder_names().len(), k);
    assert!(arm.point_names().any(|p| p == arm.tool_name()), "the tool is not among the points");
    assert!(arm.pin_names().len() >= 2 * k);
    for i in 0..n + 1 {
        match arm.coordinate_limits(i) {
            Some((lo, hi)) => {
                assert!(i < n && lo < hi, "coordinate_limits({i}) = ({lo}, {hi})");
                assert!(i == 0 && arm.slews() || (lo.is_finite() && hi.is_finite()), "stroke limits ({lo}, {hi}) of coordinate {i}");
            }
            None => assert_eq!(i, n),
        }
    }
    for j in 0..k + 1 {
        match arm.assembly_domain(j) {
            Some(d) => assert!(j < k && (d.finite() || known("assembly_domain")), "assembly_domain({j}) = {d:?}"),
            None => assert_eq!(j, k),
        }
    }
    for w in arm.warnings() {
        assert!(!w.to_string().is_empty());
        assert!(describe::names_a_field(arm.description(), &w.field), "warning names no field: {w}");
    }
    if round_trip {
        let d = arm.description();
        let toml = d.to_toml_string().expect("a built description serializes to TOML");
        assert_eq!(&Description::from_toml_str(&toml).expect("its TOML loads"), d, "TOML round trip:\n{toml}");
        let json = d.to_json_string().expect("a built description serializes to JSON");
        assert_eq!(&Description::from_json_str(&json).expect("its JSON loads"), d, "JSON round trip:\n{json}");
    }
}

// ---------------------------------------------------------------------
// Arms.

/// An arm with its loops' assembly domains (computed once: for a loop
/// whose barrel pin is on an earlier link, [`Arm::assembly_domain`] scans).
pub struct Ar<'a> {
    arm: &'a Arm,
    dom: [Option<(f64, f64)>; hydroarm::MAX_LINKS],
}

impl<'a> Ar<'a> {
    fn new(arm: &'a Arm) -> Self {
        let mut dom = [None; hydroarm::MAX_LINKS];
        for (k, d) in dom.iter_mut().enumerate() {
            *d = arm.assembly_domain(k);
        }
        Ar { arm, dom }
    }
    /// Loop k's assembly domain.
    fn domain(&self, k: usize) -> Option<(f64, f64)> {
        self.dom.get(k).copied().flatten()
    }
}

impl std::ops::Deref for Ar<'_> {
    type Target = Arm;
    fn deref(&self) -> &Arm {
        self.arm
    }
}

/// An arm built once per process, with its domains.
struct Kept {
    arm: Arm,
    dom: [Option<(f64, f64)>; hydroarm::MAX_LINKS],
}

impl Kept {
    fn new(arm: Arm) -> Self {
        let dom = Ar::new(&arm).dom;
        Kept { arm, dom }
    }
    fn ar(&self) -> Ar<'_> {
        Ar { arm: &self.arm, dom: self.dom }
    }
}

/// The presets, built once.
fn presets() -> &'static [Kept] {
    static P: OnceLock<Vec<Kept>> = OnceLock::new();
    P.get_or_init(|| {
        let arms: Vec<Arm> = hydroarm::presets::NAMES.iter().map(|n| Arm::preset(n).expect("presets build")).collect();
        for a in &arms {
            check_arm(a, true);
        }
        arms.into_iter().map(Kept::new).collect()
    })
}

/// Random arms built once per process, by a 11-bit seed: the description
/// of seed s is [`describe::random`] of the two bytes of s (the reader
/// extends them with its stream), `None` where it does not build.
fn pooled(seed: usize) -> Option<&'static Kept> {
    static POOL: [OnceLock<Option<Kept>>; POOL_SIZE] = [const { OnceLock::new() }; POOL_SIZE];
    POOL[seed % POOL_SIZE]
        .get_or_init(|| {
            let s = (seed % POOL_SIZE) as u16;
            let d = describe::random(&mut Bytes::new(&s.to_le_bytes()));
            let r = Arm::from_description(d.clone());
            check_build("pooled random description", &d, &r);
            let arm = r.ok()?;
            check_arm(&arm, true);
            Some(Kept::new(arm))
        })
        .as_ref()
}

/// The number of pooled random arms.
pub const POOL_SIZE: usize = 2048;

/// The source description of a malformed one: a preset's or a random one.
fn base_description(b: &mut Bytes) -> Description {
    if b.bool() {
        let p = presets();
        p[b.below(p.len())].arm.description().clone()
    } else {
        describe::random(b)
    }
}

/// Builds `text` as an arm file and checks the refusal: a description
/// error names a field of the parsed description, a parameter error a
/// parameter.
fn build_text(text: &str, json: bool) -> hydroarm::Result<Arm> {
    let r = if json { Arm::from_json_str(text) } else { Arm::from_toml_str(text) };
    // The parsers alone: no panic, and what parses saves and loads back.
    let parsed = if json { Description::from_json_str(text) } else { Description::from_toml_str(text) };
    match &parsed {
        Ok(d) => {
            if let Ok(t) = d.to_toml_string()
                && let Ok(back) = Description::from_toml_str(&t)
            {
                // NaN != NaN: compare the texts.
                assert_eq!(back.to_toml_string().ok(), Some(t), "TOML round trip of a parsed file");
            }
        }
        Err(e) => assert!(matches!(e, Error::ParameterFile(_)), "parsing refused with {e}"),
    }
    let _ = if json { Params::from_json_str(text) } else { Params::from_toml_str(text) };
    if let Err(e) = &r {
        assert!(!e.to_string().trim().is_empty());
        match e {
            Error::InvalidDescription { field, .. } => match &parsed {
                Ok(d) => {
                    if !describe::names_a_field(d, field) && !field_exempt(field) {
                        panic!("the error names no field of the file: {e}\nfile:\n{text}");
                    }
                }
                // Flat parameters: the description they stand for failed.
                Err(_) => {
                    let p = if json { Params::from_json_str(text) } else { Params::from_toml_str(text) };
                    let p = p.expect("a description error for text that parses neither as a description nor as flat parameters");
                    flat_params_field(&p.to_description(), e);
                }
            },
            Error::InvalidParameter { name, .. } => assert!(describe::names_a_param(name), "parameter error names no parameter: {e}"),
            Error::InconsistentParameters { .. } | Error::ParameterFile(_) => {}
            _ => panic!("loading refused with {e}\nfile:\n{text}"),
        }
    }
    r
}

/// A description error of flat parameters: it must name a parameter, but
/// names a field of the description they stand for (bug 5 of the report,
/// exempted: then it must at least name a field of that description).
fn flat_params_field(d: &Description, e: &Error) {
    let Error::InvalidDescription { field, .. } = e else { return };
    if describe::names_a_param(field) {
        return;
    }
    assert!(known("flat params field"), "flat parameters refused naming no parameter: {e}");
    assert!(describe::names_a_field(d, field), "flat parameters refused naming no field of their description: {e}");
}

/// Flat parameters built as the paper's arm: a refusal is a parameter
/// error (from [`Params::validate`]) or a description error naming a field
/// of [`Params::to_description`].
fn build_params(p: Params) -> hydroarm::Result<Arm> {
    let valid = p.validate();
    let d = p.to_description();
    let r = hydroarm::paper::arm(&p);
    match &r {
        Err(Error::InvalidParameter { name, .. }) => {
            assert!(describe::names_a_param(name), "parameter error names no parameter: {name}");
            assert!(valid.is_err());
        }
        Err(Error::InconsistentParameters { .. }) => assert!(valid.is_err()),
        Err(e @ Error::InvalidDescription { .. }) => {
            assert!(valid.is_ok(), "validate refused with {valid:?} but Arm::new with {e}");
            flat_params_field(&d, e);
        }
        Err(e) => panic!("Arm::new refused with {e}"),
        Ok(_) => assert!(valid.is_ok(), "Arm::new accepted what validate refused: {valid:?}"),
    }
    r
}

/// Decodes and runs one input. Panics where the library's contract is
/// broken (or where the library itself panics).
pub fn exercise(data: &[u8]) -> Outcome {
    let mut b = Bytes::new(data);
    // Building an arm scans each loop over its stroke range (a few ms for
    // six links); presets and pooled random arms are built once, so that
    // most inputs spend their time on calls.
    let route = match b.u8() {
        0..=119 => Route::Preset,
        120..=199 => Route::Pooled,
        200..=201 => Route::Random,
        202..=205 => Route::Params,
        206..=225 => Route::Malformed,
        226..=239 => Route::Text,
        _ => Route::Integrator,
    };
    let mut out = Outcome { route, built: None, links: 0, ok: 0, err: 0 };
    let owned: Arm;
    let arm: Ar = match route {
        Route::Preset => {
            let p = presets();
            let i = b.below(p.len());
            set_last_arm(format!("preset {}", hydroarm::presets::NAMES[i]));
            p[i].ar()
        }
        Route::Pooled => {
            let seed = b.below(POOL_SIZE);
            let Some(a) = pooled(seed) else {
                out.built = Some(false);
                return out;
            };
            out.built = Some(true);
            set_last_arm(format!("pooled random arm {seed}:\n{}", toml_of(a.arm.description())));
            a.ar()
        }
        Route::Integrator => {
            set_last_arm("none".into());
            integrator(&mut b, &mut out);
            return out;
        }
        _ => {
            let r = match route {
                Route::Params => {
                    let p = describe::params(&mut b);
                    set_last_arm(format!("flat parameters:\n{}", p.to_toml_string().unwrap_or_default()));
                    build_params(p)
                }
                Route::Random => {
                    let d = describe::random(&mut b);
                    set_last_arm(toml_of(&d));
                    let r = Arm::from_description(d.clone());
                    check_build("random description", &d, &r);
                    r
                }
                Route::Malformed => {
                    let mut d = base_description(&mut b);
                    for _ in 0..1 + b.u8() % 3 {
                        describe::mutate(&mut b, &mut d);
                    }
                    set_last_arm(toml_of(&d));
                    let r = Arm::from_description(d.clone());
                    check_build("malformed description", &d, &r);
                    r
                }
                _ => {
                    let base = base_description(&mut b);
                    let (text, json) = describe::text(&mut b, &base);
                    set_last_arm(format!("{} text:\n{text}", if json { "JSON" } else { "TOML" }));
                    build_text(&text, json)
                }
            };
            out.built = Some(r.is_ok());
            match r {
                Ok(a) => {
                    check_arm(&a, true);
                    owned = a;
                    Ar::new(&owned)
                }
                Err(_) => return out,
            }
        }
    };
    out.links = arm.links();
    for _ in 0..1 + b.u8() % 3 {
        call(&mut b, &arm, &mut out);
    }
    out
}

// ---------------------------------------------------------------------
// Arguments.

/// A stroke for loop `k` (coordinate `i`): inside the part of the domain
/// within the limits, near or on the domain's or the limits' edges,
/// outside, or any value.
fn stroke(b: &mut Bytes, arm: &Ar, i: usize, k: usize) -> f64 {
    let (min, max) = arm.coordinate_limits(i).unwrap_or((0.0, 1.0));
    let (lo, hi) = arm.domain(k).filter(|d| d.finite() && d.0 < d.1).unwrap_or((min, max));
    let (ulo, uhi) = if min.max(lo) < max.min(hi) { (min.max(lo), max.min(hi)) } else { (min, max) };
    match b.u8() % 10 {
        0..=4 => b.uniform(ulo, uhi),
        5 => {
            let e = 10f64.powi(-((b.u8() % 17) as i32)) * (hi - lo);
            if b.bool() { hi - e } else { lo + e }
        }
        6 => [lo, hi, min, max][b.below(4)],
        7 => {
            let e = 10f64.powi((b.u8() % 20) as i32 - 16);
            if b.bool() { hi + e } else { lo - e }
        }
        _ => b.f64(lo, hi),
    }
}

/// q for `arm`: of its length n (rarely another), entries as
/// [`stroke`], the slew within its limits or around.
fn q(b: &mut Bytes, arm: &Ar) -> Vec<f64> {
    let n = arm.n();
    let len = wrong_len(b, n);
    let s = arm.slews() as usize;
    (0..len)
        .map(|i| {
            if i >= n {
                b.f64(-1.0, 1.0)
            } else if i < s {
                let (lo, hi) = arm.coordinate_limits(0).unwrap_or((-3.2, 3.2));
                let (lo, hi) = (lo.max(-7.0), hi.min(7.0));
                if b.one_in(4) { b.f64(lo, hi) } else { b.uniform(lo, hi) }
            } else {
                stroke(b, arm, i, i - s)
            }
        })
        .collect()
}

/// A length: n, or one in 64 times another.
fn wrong_len(b: &mut Bytes, n: usize) -> usize {
    if b.one_in(64) { b.below(hydroarm::MAX_COORDS + 2) } else { n }
}

/// A rate vector of length n (rarely another), entries by [`Bytes::f64`].
fn rates(b: &mut Bytes, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    let len = wrong_len(b, n);
    (0..len).map(|_| if b.one_in(3) { b.f64(lo, hi) } else { b.uniform(lo, hi) }).collect()
}

/// A size of the arm (m): the largest distance of a point from the origin
/// at q, or 1.
fn size(arm: &Ar, q: &[f64]) -> f64 {
    arm.points(q).map(|p| p.iter().fold(1.0f64, |m, v| m.max(v.amax()))).unwrap_or(1.0)
}

/// A force vector: around gravity's at q (what holds the arm), or decoded.
fn forces(b: &mut Bytes, arm: &Ar, q: &[f64]) -> Vec<f64> {
    let n = arm.n();
    match arm.gravity(q) {
        Ok(g) if !b.one_in(4) => {
            let scale = g.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            let mut t = g.to_vec();
            for x in &mut t {
                *x += scale * b.f64(-0.5, 0.5);
            }
            if b.one_in(64) {
                t.truncate(wrong_len(b, n));
            }
            t
        }
        _ => rates(b, n, -3000.0, 3000.0),
    }
}

/// An IK target: the tool at a decoded q (perturbed or not), or any point.
fn target(b: &mut Bytes, arm: &Ar, q: &[f64]) -> Vector3 {
    match (b.u8() % 4, arm.ee_position(q)) {
        (0, _) | (_, Err(_)) => b.vec3(-3.0, 3.0) * size(arm, q),
        (1, Ok(e)) => e + b.vec3(-1e-6, 1e-6),
        (_, Ok(e)) => e,
    }
}

/// A tool pitch: the one at q (perturbed or not), or decoded.
fn pitch(b: &mut Bytes, arm: &Ar, q: &[f64]) -> f64 {
    match (b.u8() % 4, arm.tool_pitch(q)) {
        (0, _) | (_, Err(_)) => b.f64(-3.2, 3.2),
        (1, Ok(p)) => p + b.f64(-1e-6, 1e-6),
        (_, Ok(p)) => p,
    }
}

// ---------------------------------------------------------------------
// Calls.

/// The kinds of call, by the op byte of [`call`].
pub const OPS: [&str; 20] = [
    "closure",
    "z rates, dz_dq, R, Rdot qd",
    "points, point, ee_position, tool_pitch, pose",
    "ee_jacobian, ee_velocity, ee_acceleration, ee_jacobian_dot",
    "inverse/forward dynamics",
    "inverse/forward dynamics",
    "mass_matrix, coriolis, gravity, energy",
    "constraint_forces, pin_forces",
    "check route (residual, phi_s, M, C, g full; projected)",
    "closure_newton",
    "ik",
    "ik_with_pitch",
    "ik_near",
    "ik_path",
    "simulate",
    "simulate",
    "integrator",
    "name tables",
    "with_payload",
    "closure",
];

/// Calls and time (ns) per entry of [`OPS`], over the process.
static OP_STATS: [(std::sync::atomic::AtomicU64, std::sync::atomic::AtomicU64); 20] =
    [const { (std::sync::atomic::AtomicU64::new(0), std::sync::atomic::AtomicU64::new(0)) }; 20];

/// (kind of call, count, total ns) over the process, merged by kind.
pub fn op_stats() -> Vec<(&'static str, u64, u64)> {
    use std::sync::atomic::Ordering::Relaxed;
    let mut v: Vec<(&'static str, u64, u64)> = Vec::new();
    for (name, (c, t)) in OPS.iter().zip(&OP_STATS) {
        match v.iter_mut().find(|e| e.0 == *name) {
            Some(e) => {
                e.1 += c.load(Relaxed);
                e.2 += t.load(Relaxed);
            }
            None => v.push((name, c.load(Relaxed), t.load(Relaxed))),
        }
    }
    v
}

/// One decoded call (or a few related ones) on `arm`, timed.
fn call(b: &mut Bytes, arm: &Ar, out: &mut Outcome) {
    use std::sync::atomic::Ordering::Relaxed;
    let op = b.u8() % 20;
    let t0 = std::time::Instant::now();
    call_op(op, b, arm, out);
    let (c, t) = &OP_STATS[op as usize];
    c.fetch_add(1, Relaxed);
    t.fetch_add(t0.elapsed().as_nanos() as u64, Relaxed);
}

fn call_op(op: u8, b: &mut Bytes, arm: &Ar, out: &mut Outcome) {
    let n = arm.n();
    let q = q(b, arm);
    match op {
        0 | 19 => {
            let cl = check_val(out, "closure", arm.closure(&q));
            if let Ok(cl) = cl {
                assert_eq!(cl.z.len() + n, arm.s_len());
                let pts = arm.points_at(&cl);
                assert!(pts.finite() || known("points_at"), "points_at of a closure that succeeded: {pts:?}");
                for k in 0..arm.links() + 1 {
                    assert_eq!(cl.loop_sin_mu(k).is_some(), k < arm.links());
                }
                // A dead point is refused by everything that inverts Φz.
                if let Some((lp, _)) = cl.dead_point {
                    let z = vec![0.0; n];
                    let e = arm.inverse_dynamics(&q, &z, &z);
                    // Bug 8 (report): a stroke within an ulp outside the
                    // domain's edge closes (flagged as a dead point) but
                    // inverse_dynamics calls it out of assembly.
                    let edge = matches!(&e, Err(Error::OutOfAssembly { lp: l, .. }) if *l == lp) && known("dead point at the domain edge");
                    assert!(edge || matches!(&e, Err(Error::DeadPoint { lp: l, .. }) if *l == lp), "dead point of {lp} not refused: {e:?}");
                }
                // The closed form closes the loops.
                let f = arm.residual(&cl.s());
                if let Ok(f) = &f
                    && cl.dead_point.is_none()
                {
                    let tol = 1e-9 * size(arm, &q);
                    assert!(f.amax() <= tol || known("residual"), "closure at {q:?} leaves residual {}", f.amax());
                }
            }
        }
        1 => {
            let qd = rates(b, n, -2.0, 2.0);
            let qdd = rates(b, n, -5.0, 5.0);
            check_val(out, "z_velocity", arm.z_velocity(&q, &qd)).ok();
            check_val(out, "z_acceleration", arm.z_acceleration(&q, &qd, &qdd)).ok();
            check_val(out, "dz_dq", arm.dz_dq(&q)).ok();
            check_val(out, "r_matrix", arm.r_matrix(&q)).ok();
            check_val(out, "r_dot_qd", arm.r_dot_qd(&q, &qd)).ok();
        }
        2 => {
            check_val(out, "points", arm.points(&q)).ok();
            let names: Vec<&str> = arm.point_names().collect();
            let name = if b.one_in(8) { "nope" } else { names[b.below(names.len())] };
            let r = arm.point(&q, name);
            if name == "nope" {
                assert!(r.is_err());
            }
            check_val(out, "point", r).ok();
            check_val(out, "ee_position", arm.ee_position(&q)).ok();
            check_val(out, "tool_pitch", arm.tool_pitch(&q)).ok();
            check_val(out, "pose", arm.pose(&q)).ok();
        }
        3 => {
            let qd = rates(b, n, -2.0, 2.0);
            let qdd = rates(b, n, -5.0, 5.0);
            check_val(out, "ee_jacobian", arm.ee_jacobian(&q)).ok();
            check_val(out, "ee_velocity", arm.ee_velocity(&q, &qd)).ok();
            check_val(out, "ee_acceleration", arm.ee_acceleration(&q, &qd, &qdd)).ok();
            check_val(out, "ee_jacobian_dot", arm.ee_jacobian_dot(&q, &qd)).ok();
        }
        4 | 5 => {
            let qd = rates(b, n, -2.0, 2.0);
            let qdd = rates(b, n, -5.0, 5.0);
            let tau = check_val(out, "inverse_dynamics", arm.inverse_dynamics(&q, &qd, &qdd));
            if let Ok(t) = tau {
                check_val(out, "forward_dynamics", arm.forward_dynamics(&q, &qd, &t)).ok();
            }
            let tau = forces(b, arm, &q);
            check_val(out, "forward_dynamics", arm.forward_dynamics(&q, &qd, &tau)).ok();
        }
        6 => {
            let qd = rates(b, n, -2.0, 2.0);
            check_val(out, "mass_matrix", arm.mass_matrix(&q)).ok();
            check_val(out, "coriolis", arm.coriolis(&q, &qd)).ok();
            check_val(out, "gravity", arm.gravity(&q)).ok();
            check_val(out, "energy", arm.energy(&q, &qd)).ok();
        }
        7 => {
            let qd = rates(b, n, -2.0, 2.0);
            let qdd = rates(b, n, -5.0, 5.0);
            check_val(out, "constraint_forces", arm.constraint_forces(&q, &qd, &qdd)).ok();
            let pf = check_val(out, "pin_forces", arm.pin_forces(&q, &qd, &qdd));
            if let Ok(pf) = pf {
                let np = arm.point_names().len();
                assert_eq!(pf.len(), arm.pin_names().len());
                assert!(pf.iter().all(|(i, _)| *i < np), "pin index out of range");
            }
        }
        8 => check_route(b, arm, &q, out),
        9 => {
            let ns = arm.s_len();
            let nz = ns - n;
            let z0: Vec<f64> = match arm.closure(&q) {
                Ok(cl) if !b.one_in(3) => cl.z.iter().map(|z| z + b.f64(-0.3, 0.3) * b.unit()).collect(),
                _ => (0..wrong_len(b, nz)).map(|_| b.f64(-3.2, 3.2)).collect(),
            };
            let tol = match b.u8() % 4 {
                0 => 1e-12,
                1 => 0.0,
                _ => b.f64(1e-15, 1e-6),
            };
            let max_iter = if b.one_in(32) { 1001 + b.below(10) } else { b.below(25) };
            check_val(out, "closure_newton", arm.closure_newton(&q, &z0, tol, max_iter)).ok();
        }
        10 => {
            let t = target(b, arm, &q);
            let sols = check_val(out, "ik", arm.ik(&t));
            if let Ok(s) = &sols {
                check_ik(arm, &t, None, s);
            }
        }
        11 => {
            let t = target(b, arm, &q);
            let p = pitch(b, arm, &q);
            let sols = check_val(out, "ik_with_pitch", arm.ik_with_pitch(&t, p));
            if let Ok(s) = &sols {
                check_ik(arm, &t, Some(p), s);
            }
        }
        12 => {
            let t = target(b, arm, &q);
            let p = if b.bool() { Some(pitch(b, arm, &q)) } else { None };
            let prev = self::q(b, arm);
            let sol = check_val(out, "ik_near", arm.ik_near(&t, p, &prev));
            if let Ok(s) = sol {
                check_ik(arm, &t, p, &[s]);
            }
        }
        13 => ik_path(b, arm, out),
        14 | 15 => simulation(b, arm, out),
        16 => integrator(b, out),
        17 => {
            // The arm's tables.
            let _ = (arm.triangle_names(), arm.dependent_names(), arm.pin_names().count(), arm.warnings().len());
            let _ = arm.coordinate_limits(b.below(10));
            if b.one_in(16) {
                let _ = arm.assembly_domain(b.below(10));
            }
            assert_eq!(arm.description().links.len(), arm.links());
        }
        _ => {
            // 18: another payload: the arm rebuilt (rarely: a rebuild scans
            // every loop).
            if !b.one_in(16) {
                return;
            }
            let payload = Payload {
                mass: b.f64(0.0, 500.0),
                inertia: if b.bool() { Some(Inertia { zz: b.f64(0.0, 10.0), xx: None, yy: if b.bool() { Some(b.f64(0.0, 10.0)) } else { None }, xy: 0.0 }) } else { None },
            };
            let mut d = arm.description().clone();
            d.payload = payload.clone();
            let r = arm.with_payload(payload);
            check_build("with_payload", &d, &r);
            if let Ok(a) = &r {
                check_arm(a, false);
                check_val(out, "gravity", a.gravity(&q)).ok();
                let a = Ar::new(a);
                let qa = self::q(b, &a);
                check_val(out, "inverse_dynamics", a.inverse_dynamics(&qa, &vec![0.0; a.n()], &vec![0.0; a.n()])).ok();
            }
        }
    }
}

/// Every IK solution is finite, within the limits, and puts the tool on
/// the target (at the pitch).
fn check_ik(arm: &Ar, target: &Vector3, pitch: Option<f64>, sols: &[hydroarm::IkSolution]) {
    let scale = 1f64.max(target.amax());
    for s in sols {
        assert_eq!(s.q.len(), arm.n());
        for (i, &x) in s.q.iter().enumerate() {
            let (lo, hi) = arm.coordinate_limits(i).unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
            let slack = 1e-8 * (1.0 + lo.abs().max(hi.abs()).min(1e300));
            assert!(x >= lo - slack && x <= hi + slack || known("ik limits"), "ik solution {:?} has q[{i}] outside [{lo}, {hi}]", s.q);
        }
        // Bug 6 (report): ik_near keeps a previous slew angle so large that
        // its rounding (or 2π) is no longer small, and its q then misses the
        // target.
        let huge_slew = arm.slews() && s.q[0].abs() > 1e6 && known("ik_near huge slew");
        if let Ok(e) = arm.ee_position(&s.q)
            && !huge_slew
        {
            let tol = 1e-6 * scale.max(size(arm, &s.q));
            assert!((e - target).amax() <= tol || known("ik target"), "ik solution {:?} puts the tool at {e:?}, target {target:?}", s.q);
        }
        if let (Some(p), Ok(tp)) = (pitch, arm.tool_pitch(&s.q)) {
            let d = hydroarm::check_route::wrap_angle(tp - p).abs();
            assert!(d <= 1e-6 || known("ik pitch"), "ik solution {:?} has pitch {tp}, asked {p}", s.q);
        }
    }
}

/// The matrix route: s = (q, z) near the closure's or decoded, ṡ decoded.
fn check_route(b: &mut Bytes, arm: &Ar, q: &[f64], out: &mut Outcome) {
    let ns = arm.s_len();
    let s: Vec<f64> = match arm.closure(q) {
        Ok(cl) if !b.one_in(4) => {
            let d = if b.bool() { 0.0 } else { b.f64(-1e-3, 1e-3) };
            cl.s().iter().map(|x| x + d).collect()
        }
        _ => (0..wrong_len(b, ns)).map(|_| b.f64(-3.0, 3.0)).collect(),
    };
    let sd: Vec<f64> = (0..wrong_len(b, ns)).map(|_| b.f64(-2.0, 2.0)).collect();
    check_val(out, "residual", arm.residual(&s)).ok();
    check_val(out, "phi_s", arm.phi_s(&s)).ok();
    check_val(out, "phi_s_dot_sd", arm.phi_s_dot_sd(&s, &sd)).ok();
    check_val(out, "mass_matrix_full", arm.mass_matrix_full(&s)).ok();
    check_val(out, "coriolis_full", arm.coriolis_full(&s, &sd)).ok();
    check_val(out, "gravity_full", arm.gravity_full(&s)).ok();
    let qd = rates(b, arm.n(), -2.0, 2.0);
    check_val(out, "projected", arm.projected(q, &qd)).ok();
}

/// `ik_path` of a short path of tool positions at decoded states, with or
/// without pitches and a start, into an output of the right length or not.
fn ik_path(b: &mut Bytes, arm: &Ar, out: &mut Outcome) {
    let len = b.below(5);
    let mut targets = Vec::with_capacity(len);
    let mut pitches = Vec::with_capacity(len);
    for _ in 0..len {
        let qk = q(b, arm);
        targets.push(target(b, arm, &qk));
        pitches.push(pitch(b, arm, &qk));
    }
    if b.one_in(16) {
        pitches.pop();
    }
    let with_pitch = arm.links() >= 3 && b.bool();
    let q0 = if b.bool() { Some(q(b, arm)) } else { None };
    let mut buf = vec![Coords::zeros(0); if b.one_in(16) { len + 1 } else { len }];
    let r = arm.ik_path(&targets, with_pitch.then_some(pitches.as_slice()), q0.as_deref(), &mut buf);
    match r {
        Ok(()) => {
            out.ok += 1;
            assert!(buf.iter().all(|v| v.finite() && v.len() == arm.n()), "ik_path output {buf:?}");
        }
        Err(e) => {
            out.err += 1;
            assert!(!e.to_string().is_empty());
            check_error("ik_path", &e.error);
            assert!(e.index <= len, "ik_path error index {} > {len}", e.index);
            if buf.len() == len {
                assert!(buf[..e.index].iter().all(|v| v.finite()), "ik_path output before the failure {buf:?}");
            }
        }
    }
}

/// A short simulation under a decoded force law and options; bounded by
/// its step budget.
fn simulation(b: &mut Bytes, arm: &Ar, out: &mut Outcome) {
    let n = arm.n();
    let s = arm.slews() as usize;
    let q0: Vec<f64> = if b.one_in(4) {
        q(b, arm)
    } else {
        // Inside the limits and the domain: a run that gets going.
        (0..n)
            .map(|i| {
                let (lo, hi) = arm.coordinate_limits(i).unwrap_or((-1.0, 1.0));
                let (lo, hi) = (lo.max(-3.0), hi.min(3.0));
                let (lo, hi) = match (i >= s).then(|| arm.domain(i - s)).flatten() {
                    Some((a, c)) if lo.max(a) < hi.min(c) => (lo.max(a), hi.min(c)),
                    _ => (lo, hi),
                };
                lo + (0.1 + 0.8 * b.unit()) * (hi - lo)
            })
            .collect()
    };
    let qd0: Vec<f64> = (0..wrong_len(b, n)).map(|i| if i < s { b.f64_mostly(-1.0, 1.0) } else { b.f64_mostly(-0.2, 0.2) }).collect();
    let t0 = if b.bool() { 0.0 } else { b.f64_mostly(-1.0, 1.0) };
    let t_span = (t0, t0 + b.f64_mostly(-0.1, 0.1));
    let base = arm.gravity(&q0).map(|g| g.to_vec()).unwrap_or_else(|_| vec![100.0; n]);
    let scale = base.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let tau0: Vec<f64> = base.iter().map(|g| g + scale * b.f64_mostly(-0.3, 0.3)).collect();
    let gain = b.f64_mostly(0.0, 10.0) * scale;
    let fail = b.u8() % 6;
    let t_fail = b.f64(t_span.0.min(t_span.1), t_span.0.max(t_span.1));
    let q_ref = q0.clone();
    let law = |t: f64, q: &Coords, qd: &Coords| -> Result<Coords, &'static str> {
        if fail > 0 && t >= t_fail {
            let mut v = Coords::from_slice(&tau0).unwrap_or(Coords::zeros(0));
            match fail {
                1 => v.iter_mut().for_each(|x| *x = f64::NAN),
                2 => {
                    let last = v.len() - 1;
                    v[last] = f64::INFINITY;
                }
                3 => return Err("force law failed"),
                4 => v.iter_mut().for_each(|x| *x *= 1e300),
                _ => return Ok(Coords::zeros(n + 1)),
            }
            return Ok(v);
        }
        let mut v = Coords::zeros(n);
        for i in 0..n.min(q.len()).min(q_ref.len()) {
            v[i] = tau0[i] - gain * (q[i] - q_ref[i]) - gain.sqrt() * qd[i];
        }
        Ok(v)
    };
    let mut opts = SimOptions::with_tolerances(b.f64_mostly(1e-10, 1e-3), b.f64_mostly(1e-12, 1e-6));
    opts.integrator.max_steps = 1 + b.below(48);
    if b.bool() {
        opts.integrator.min_step = b.f64_mostly(0.0, 1e-3);
    }
    if b.bool() {
        opts.integrator.max_step = b.f64_mostly(1e-4, 1.0);
    }
    if b.one_in(4) {
        opts.integrator.first_step = Some(b.f64_mostly(1e-6, 1e-2));
    }
    if b.one_in(4) {
        opts.integrator.event_tol = b.f64_mostly(1e-14, 1e-6);
    }
    if b.one_in(16) {
        opts.integrator.fixed_step = Some(b.f64_mostly(1e-3, 0.05));
    }
    let names = arm.limit_names();
    let unknown = b.one_in(32);
    for name in names.iter().take(2 * n) {
        if b.one_in(4) {
            opts.terminal.push(name.clone());
        }
    }
    if unknown {
        opts.terminal.push("nope_max".into());
    }
    if b.one_in(4) {
        let k = b.below(6);
        let mut te: Vec<f64> = (0..k).map(|_| t_span.0 + (t_span.1 - t_span.0) * b.unit()).collect();
        if !b.one_in(4) {
            te.sort_by(|a, c| if t_span.1 >= t_span.0 { a.total_cmp(c) } else { c.total_cmp(a) });
        }
        opts.t_eval = Some(te);
    }
    let max_steps = opts.integrator.max_steps;
    let size = size(arm, &q0);
    match arm.simulate(law, t_span, &q0, &qd0, &opts) {
        Ok(sim) => {
            out.ok += 1;
            assert!(!unknown, "simulate accepted an unknown terminal limit");
            let dir = if t_span.1 >= t_span.0 { 1.0 } else { -1.0 };
            assert!(sim.n_accepted <= max_steps, "{} accepted steps > max_steps {max_steps}", sim.n_accepted);
            assert!(sim.t.iter().all(|t| t.is_finite()), "non-finite output time");
            assert!(sim.q.iter().chain(&sim.qd).all(|v| v.finite() && v.len() == n), "non-finite output state, status {}", sim.status);
            assert!(sim.energy.iter().all(|e| e.finite()), "non-finite energy");
            assert!(sim.residual.iter().all(|r| r.is_finite() && *r <= 1e-9 * size) || known("simulate residual"), "loop residual {:?}", sim.residual);
            assert!(sim.q_final.finite() && sim.qd_final.finite() && sim.t_final.is_finite(), "non-finite final state");
            assert!(sim.crossings.iter().all(|c| c.q.finite() && c.qd.finite() && c.t.is_finite() && c.limit < names.len()));
            assert!(sim.t.windows(2).all(|w| dir * (w[1] - w[0]) >= 0.0), "output times out of order");
            assert!(dir * (sim.t_final - t_span.0) >= 0.0 && dir * (t_span.1 - sim.t_final) >= 0.0, "t_final outside t_span");
            assert!(!sim.status.to_string().is_empty());
            match &sim.status {
                SimStatus::Completed => assert_eq!(sim.t_final, t_span.1),
                SimStatus::NonFiniteForce { value, index, .. } => assert!(!value.is_finite() || *index != n - 1 || fail == 5),
                SimStatus::ForceLawFailed { .. } => assert_eq!(fail, 3),
                SimStatus::Stopped { limit, name, .. } => assert_eq!(&names[*limit], name),
                SimStatus::ModelFailed { error, .. } => check_error("simulate status", error),
                SimStatus::NonFiniteDerivative { .. } | SimStatus::StepUnderflow { .. } | SimStatus::MaxStepsExceeded { .. } => {}
            }
        }
        Err(Error::InvalidDescription { field, .. }) if unknown && field == "terminal" => out.err += 1,
        Err(e) => {
            out.err += 1;
            check_error("simulate", &e);
        }
    }
}

/// The bare integrator on a linear system whose right-hand side may turn
/// NaN, huge or failing, with decoded options: `solve_ivp`, an `Ivp` with
/// an event and output times, and the stepper by hand.
fn integrator(b: &mut Bytes, out: &mut Outcome) {
    let y0 = SVector::<f64, 2>::new(b.f64(-10.0, 10.0), b.f64(-10.0, 10.0));
    let k = b.f64(-100.0, 100.0);
    let how = b.u8() % 5;
    let t_fail = b.f64(0.0, 2.0);
    let rhs = move |t: f64, y: &SVector<f64, 2>| -> Result<SVector<f64, 2>, ()> {
        if t.abs() >= t_fail.abs() {
            match how {
                0 => return Ok(SVector::repeat(f64::NAN)),
                1 => return Ok(y * 1e300),
                2 => return Err(()),
                _ => {}
            }
        }
        Ok(SVector::<f64, 2>::new(y[1], -k * y[0]))
    };
    let mut opts = Options::<2>::with_tolerances(b.f64_mostly(1e-12, 1e-2), 1e-8);
    opts.atol = Atol::Scalar(b.f64_mostly(1e-14, 1e-4));
    opts.max_steps = 1 + b.below(2000);
    if b.bool() {
        opts.fixed_step = Some(b.f64_mostly(1e-4, 0.5));
    }
    if b.bool() {
        opts.min_step = b.f64_mostly(0.0, 1e-2);
    }
    if b.one_in(8) {
        opts.state_len = Some(b.below(4));
    }
    let t1 = b.f64(-3.0, 3.0);
    let mode = b.u8() % 3;
    let r = match mode {
        0 => solve_ivp(rhs, (0.0, t1), y0, &opts),
        1 => {
            let level = b.f64(-5.0, 5.0);
            let te: Vec<f64> = (0..b.below(5)).map(|_| t1 * b.unit()).collect();
            Ivp::new(rhs, (0.0, t1), y0).options(opts).event(Event::component(0, level).terminal(b.bool())).t_eval(&te).solve()
        }
        _ => {
            match Dopri5::new(0.0, y0, t1, &opts) {
                Ok(mut st) => {
                    out.ok += 1;
                    let mut f = rhs;
                    for _ in 0..200 {
                        match st.step(&mut f) {
                            Ok(_) => {
                                assert!(st.y().finite() && st.t().is_finite(), "stepper state {:?} at {}", st.y(), st.t());
                                if let Some((a, c)) = st.last_step() {
                                    let tm = 0.5 * (a + c);
                                    let yd = st.dense(tm);
                                    // Bug 10 (report): the dense output
                                    // overflows inside a finite step.
                                    assert!(
                                        yd.is_none_or(|y| y.finite()) || known("stepper dense"),
                                        "dense output {yd:?} at {tm} of the step ({a}, {c}) to y = {:?}; y0 = {y0:?}, k = {k}, rhs fails ({how}) from |t| = {t_fail}, t1 = {t1}, {opts:?}",
                                        st.y()
                                    );
                                }
                            }
                            Err(_) => break,
                        }
                    }
                }
                Err(e) => {
                    out.err += 1;
                    check_error("Dopri5::new", &e);
                }
            }
            return;
        }
    };
    match r {
        Ok(sol) => {
            out.ok += 1;
            assert!(sol.n_accepted <= opts.max_steps);
            assert!(sol.t.iter().all(|t| t.is_finite()) && sol.t_final.is_finite());
            assert!(sol.y.iter().all(|y| y.finite()) && sol.y_final.finite(), "non-finite y with status {:?}", sol.status);
            assert!(sol.events.iter().all(|h| h.t.is_finite() && h.y.finite()));
        }
        Err(e) => {
            out.err += 1;
            assert!(matches!(e, Error::InvalidOption { .. } | Error::NonFinite { .. }), "solve_ivp refused with {e}");
        }
    }
}
