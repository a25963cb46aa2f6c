//! Exact derivatives of the dynamics (docs/model.md §12), each against
//! independent routes, on every preset (1000 random states each) and the
//! random arms of the class (K = 1…4, both loop kinds, slewing and fixed
//! bases, local and non-local loops, payloads):
//!
//! - central differences refined by Richardson (O(h⁴)) of the f64
//!   dynamics: ≤ 1e-6 of each matrix's largest entry;
//! - exact second routes (≤ 1e-12): ∂τ/∂q through the other recursion (the
//!   Kane sweep over dual numbers against the Newton–Euler pass over dual
//!   numbers, on arms whose loops are local); ∂τ/∂q̇ by polarisation of the
//!   velocity terms C̄(q, q̇)q̇, a quadratic form in q̇, whose central
//!   difference is exact for any step (any arm); ∂τ/∂q̈ against
//!   `mass_matrix`, ∂q̈/∂τ against its inverse (nalgebra's LU), ∂q̈/∂(q, q̇)
//!   against −M̄⁻¹ ∂τ/∂(q, q̇) of inverse dynamics at the solved q̈ through
//!   the Kane sweep (on local arms; forward dynamics' own derivatives take
//!   the Newton–Euler pass), relative to the product's scale
//!   max (|M̄⁻¹| |∂τ|)_ij.

use crate::arms::{all_cases, full, random_q, random_qd, random_qdd, random_tau, rel_err, richardson, Rng, Worst};
use crate::common::dm;
use hydroarm::nalgebra::DMatrix;
use hydroarm::{Arm, Coords, Error, FixedMat};

/// Runs `f` on a thread with a 256 MB stack: this test profile is
/// unoptimised, where a dual pass's frame is 0.3–3 MB (docs/model.md §13).
fn big_stack(f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new().stack_size(256 << 20).spawn(f).expect("thread").join().unwrap_or_else(|e| std::panic::resume_unwind(e));
}

/// The used n × n part as a DMatrix.
fn mat<const R: usize, const C: usize>(m: &FixedMat<R, C>) -> DMatrix<f64> {
    dm(m).view((0, 0), (m.nrows(), m.ncols())).into_owned()
}

/// max |a − b| over the largest |b| (at least `floor`).
fn mat_err(a: &DMatrix<f64>, b: &DMatrix<f64>, floor: f64) -> f64 {
    rel_err(a.as_slice(), b.as_slice(), floor)
}

/// The error of `exact` against Richardson differences of f at two steps
/// (1e-4 and 2e-5: truncation falls as h⁴, rounding grows as 1/h; the
/// smaller error is the differences' own best).
fn fd_err(exact: &DMatrix<f64>, floor: f64, mut f: impl FnMut(usize, f64) -> Coords) -> f64 {
    let n = exact.nrows();
    [1e-4, 2e-5].iter().map(|&h| mat_err(exact, &fd_jacobian(n, h, &mut f), floor)).fold(f64::INFINITY, f64::min)
}

/// Column j of ∂f/∂x_j by Richardson, f evaluated at x + δ e_j.
fn fd_jacobian(n: usize, h: f64, mut f: impl FnMut(usize, f64) -> Coords) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(n, n);
    for j in 0..n {
        let col = richardson(&mut |delta| f(j, delta).as_slice().to_vec(), h);
        for i in 0..n {
            out[(i, j)] = col[i];
        }
    }
    out
}

fn plus(x: &Coords, j: usize, d: f64) -> Coords {
    let mut y = *x;
    y[j] += d;
    y
}

/// States per case: 1000 for a preset, 4 per random arm (1000 with
/// `HYDROARM_FULL=1`).
fn states(preset: bool) -> usize {
    if preset || full() { 1000 } else { 4 }
}

#[test]
fn inverse_dynamics_derivatives_equal_differences_and_the_other_routes() {
    big_stack(|| {
        let mut fd_q = Worst::new("dtau/dq vs Richardson differences", 1e-6);
        let mut fd_qd = Worst::new("dtau/dqd vs Richardson differences", 1e-6);
        let mut kane = Worst::new("dtau/d(q, qd) Kane dual vs Newton-Euler dual", 1e-12);
        let mut polar = Worst::new("dtau/dqd vs polarisation of C(q, qd) qd", 1e-12);
        let mut mass = Worst::new("dtau/dqdd vs mass_matrix", 1e-14);
        let mut tau = Worst::new("tau vs inverse_dynamics", 1e-15);
        for case in all_cases() {
            let arm = &case.arm;
            let n = arm.n();
            let mut rng = Rng::new(0xD1FF ^ case.name.len() as u64);
            for _ in 0..states(case.preset) {
                let Some(q) = random_q(arm, &mut rng, 0.1) else { continue };
                let qd = random_qd(arm, &mut rng, 1.0);
                let qdd = random_qdd(arm, &mut rng);
                let at = || format!("{} q {:?} qd {:?} qdd {:?}", case.name, q.as_slice(), qd.as_slice(), qdd.as_slice());
                let d = arm.inverse_dynamics_derivatives(&q, &qd, &qdd).unwrap_or_else(|e| panic!("{}: {e}", at()));
                let t = arm.inverse_dynamics(&q, &qd, &qdd).unwrap();
                tau.add(rel_err(&d.tau, &t, 1.0), at);
                let (dq, dqd) = (mat(&d.dtau_dq), mat(&d.dtau_dqd));
                // Differences: steps in m (and rad, m/s, rad/s).
                fd_q.add(fd_err(&dq, 1.0, |j, h| arm.inverse_dynamics(&plus(&q, j, h), &qd, &qdd).unwrap()), at);
                fd_qd.add(fd_err(&dqd, 1e-3, |j, h| arm.inverse_dynamics(&q, &plus(&qd, j, h), &qdd).unwrap()), at);
                // C̄(q, q̇)q̇ is a quadratic form in q̇: its central difference is
                // exact for any step, here of the size of q̇ itself.
                let sigma = qd.as_slice().iter().fold(0.1f64, |m, x| m.max(x.abs()));
                let mut pol = DMatrix::zeros(n, n);
                for j in 0..n {
                    let (p, m) = (arm.coriolis(&q, &plus(&qd, j, sigma)).unwrap(), arm.coriolis(&q, &plus(&qd, j, -sigma)).unwrap());
                    for i in 0..n {
                        pol[(i, j)] = (p[i] - m[i]) / (2.0 * sigma);
                    }
                }
                polar.add(mat_err(&dqd, &pol, 1e-3), at);
                mass.add(mat_err(&mat(&d.dtau_dqdd), &mat(&arm.mass_matrix(&q).unwrap()), 1e-3), at);
                if arm.local_loops() {
                    let k = arm.inverse_dynamics_derivatives_by_kane(&q, &qd, &qdd).unwrap();
                    kane.add(mat_err(&mat(&k.dtau_dq), &dq, 1.0).max(mat_err(&mat(&k.dtau_dqd), &dqd, 1e-3)), at);
                }
            }
        }
        for w in [&fd_q, &fd_qd, &kane, &polar, &mass, &tau] {
            w.finish();
        }
    });
}

#[test]
fn forward_dynamics_derivatives_equal_differences_and_inverse_dynamics() {
    big_stack(|| {
        let mut fd_q = Worst::new("dqdd/dq vs Richardson differences", 1e-6);
        let mut fd_qd = Worst::new("dqdd/dqd vs Richardson differences", 1e-6);
        let mut inv = Worst::new("dqdd/d(q, qd) vs -Mbar^-1 dtau/d(q, qd) at qdd", 1e-12);
        let mut minv = Worst::new("dqdd/dtau vs the inverse of mass_matrix", 1e-12);
        for case in all_cases() {
            let arm = &case.arm;
            let mut rng = Rng::new(0xFD ^ case.name.len() as u64);
            for _ in 0..states(case.preset) {
                let Some(q) = random_q(arm, &mut rng, 0.1) else { continue };
                let qd = random_qd(arm, &mut rng, 1.0);
                let tau = random_tau(arm, &q, &mut rng);
                let at = || format!("{} q {:?} qd {:?} tau {:?}", case.name, q.as_slice(), qd.as_slice(), tau.as_slice());
                let f = arm.forward_dynamics_derivatives(&q, &qd, &tau).unwrap_or_else(|e| panic!("{}: {e}", at()));
                let qdd = arm.forward_dynamics(&q, &qd, &tau).unwrap();
                assert_eq!(f.qdd.as_slice(), qdd.as_slice(), "{}", at());
                let (dq, dqd) = (mat(&f.dqdd_dq), mat(&f.dqdd_dqd));
                fd_q.add(fd_err(&dq, 1.0, |j, h| arm.forward_dynamics(&plus(&q, j, h), &qd, &tau).unwrap()), at);
                fd_qd.add(fd_err(&dqd, 1.0, |j, h| arm.forward_dynamics(&q, &plus(&qd, j, h), &tau).unwrap()), at);
                let m = mat(&arm.mass_matrix(&q).unwrap());
                let m_inv = m.clone().lu().try_inverse().expect("M̄ is regular away from dead points");
                minv.add(mat_err(&mat(&f.dqdd_dtau), &m_inv, 1e-6), at);
                // Through the other recursion where there is one (local loops):
            // forward dynamics' own derivatives use the Newton–Euler pass.
            let i = if arm.local_loops() { arm.inverse_dynamics_derivatives_by_kane(&q, &qd, &qdd) } else { arm.inverse_dynamics_derivatives(&q, &qd, &qdd) }.unwrap();
                // Relative to the product's own scale, max (|M̄⁻¹| |∂τ|)_ij (its
                // rounding bound), not to its entries, which cancel.
                let prod_err = |x: &DMatrix<f64>, t: &DMatrix<f64>| {
                    let scale = (m_inv.abs() * t.abs()).max().max(1e-300);
                    (x - (-&m_inv * t)).abs().max() / scale
                };
                inv.add(prod_err(&dq, &mat(&i.dtau_dq)).max(prod_err(&dqd, &mat(&i.dtau_dqd))), at);
            }
        }
        for w in [&fd_q, &fd_qd, &inv, &minv] {
            w.finish();
        }
    });
}

#[test]
fn derivatives_refuse_what_the_dynamics_refuse_with_the_same_error() {
    big_stack(|| {
        let arm = Arm::default();
        let z = Coords::zeros(3);
        // The paper's arm at a dead point of its first loop, and strokes its
        // loops cannot take.
        for q in [[0.0, 0.3, 0.2], [0.0, 5.0, 0.1], [0.0, 0.1, -5.0]] {
            let q = Coords::from_slice(&q).unwrap();
            let id = arm.inverse_dynamics(&q, &z, &z).unwrap_err().to_string();
            let fd = arm.forward_dynamics(&q, &z, &z).unwrap_err().to_string();
            assert_eq!(arm.inverse_dynamics_derivatives(&q, &z, &z).unwrap_err().to_string(), id);
            assert_eq!(arm.forward_dynamics_derivatives(&q, &z, &z).unwrap_err().to_string(), fd);
        }
        let q = Coords::from_slice(&[0.0, 0.1, 0.1]).unwrap();
        match arm.inverse_dynamics_derivatives(&q, &Coords::zeros(2), &z) {
            Err(Error::WrongLength { name: "qd", len: 2, expected: 3 }) => {}
            other => panic!("expected a length error, got {other:?}"),
        }
        let nan = Coords::from_slice(&[0.0, f64::NAN, 0.0]).unwrap();
        match arm.forward_dynamics_derivatives(&q, &z, &nan) {
            Err(Error::NonFinite { name: "tau", index: 1, .. }) => {}
            other => panic!("expected a non-finite error, got {other:?}"),
        }
    });
}

/// The linearised arm (docs/model.md §13.1): A and B against differences
/// of f(x, u) = (q̇, q̈(q, q̇, τ)), the zero-order-hold pair against
/// nalgebra's matrix exponential (Padé, an independent algorithm) of the
/// augmented matrix [[A, B], [0, 0]] h.
#[test]
fn linearization_and_its_zero_order_hold_pair() {
    big_stack(|| {
        let mut fd_ab = Worst::new("linearize A, B vs differences of f(x, u)", 1e-6);
        let mut zoh = Worst::new("linearize A_d, B_d vs nalgebra exp (Pade)", 1e-12);
        for case in crate::arms::presets() {
            let arm = &case.arm;
            let n = arm.n();
            let mut rng = Rng::new(0x11E);
            for _ in 0..50 {
                let Some(q) = random_q(arm, &mut rng, 0.1) else { continue };
                let qd = random_qd(arm, &mut rng, 1.0);
                let tau = random_tau(arm, &q, &mut rng);
                for dt in [1e-3, 0.02] {
                    let at = || format!("{} q {:?} dt {dt}", case.name, q.as_slice());
                    let l = arm.linearize(&q, &qd, &tau, dt).unwrap();
                    let (a, b) = (mat(&l.a), mat(&l.b));
                    // f at x + δ e_j, u + δ e_j.
                    let f = |q: &Coords, qd: &Coords, tau: &Coords| -> Vec<f64> {
                        let qdd = arm.forward_dynamics(q, qd, tau).unwrap();
                        qd.as_slice().iter().chain(qdd.as_slice()).copied().collect()
                    };
                    let mut na = DMatrix::zeros(2 * n, 2 * n);
                    let mut nb = DMatrix::zeros(2 * n, n);
                    for j in 0..n {
                        let cq = richardson(&mut |h| f(&plus(&q, j, h), &qd, &tau), 1e-5);
                        let cqd = richardson(&mut |h| f(&q, &plus(&qd, j, h), &tau), 1e-5);
                        let scale = tau.as_slice().iter().fold(1.0f64, |m, x| m.max(x.abs()));
                        let ctau = richardson(&mut |h| f(&q, &qd, &plus(&tau, j, h * scale)), 1e-5);
                        for i in 0..2 * n {
                            na[(i, j)] = cq[i];
                            na[(i, n + j)] = cqd[i];
                            nb[(i, j)] = ctau[i] / scale;
                        }
                    }
                    fd_ab.add(mat_err(&a, &na, 1.0).max(mat_err(&b, &nb, 1e-9)), at);
                    let mut aug = DMatrix::zeros(3 * n, 3 * n);
                    aug.view_mut((0, 0), (2 * n, 2 * n)).copy_from(&(&a * dt));
                    aug.view_mut((0, 2 * n), (2 * n, n)).copy_from(&(&b * dt));
                    let e = aug.exp();
                    let (ad, bd) = (mat(&l.a_d), mat(&l.b_d));
                    zoh.add(mat_err(&ad, &e.view((0, 0), (2 * n, 2 * n)).into_owned(), 1.0).max(mat_err(&bd, &e.view((0, 2 * n), (2 * n, n)).into_owned(), 1e-12)), at);
                }
            }
        }
        fd_ab.finish();
        zoh.finish();
        let arm = Arm::default();
        let (q, z) = (Coords::from_slice(&[0.0, 0.1, 0.1]).unwrap(), Coords::zeros(3));
        let g = arm.gravity(&q).unwrap();
        let l = arm.linearize(&q, &z, &g, 0.0).unwrap();
        assert_eq!(mat(&l.a_d), DMatrix::identity(6, 6));
        assert!(mat(&l.b_d).iter().all(|&x| x == 0.0));
        match arm.linearize(&q, &z, &g, -1e-3) {
            Err(Error::InvalidOption { name: "dt", .. }) => {}
            other => panic!("expected a dt error, got {other:?}"),
        }
    });
}

/// The tool pitch's row of the task-space Jacobian and its rate: J_p
/// against differences of `tool_pitch`, J̇_p against the directional
/// difference of J_p along q̇ (every arm of the suite).
#[test]
fn pitch_jacobian_and_its_rate_equal_differences() {
    let mut jp_w = Worst::new("pitch_jacobian vs differences of tool_pitch", 1e-6);
    let mut jd_w = Worst::new("pitch_jacobian_dot vs d/dt pitch_jacobian", 1e-6);
    for case in all_cases() {
        let arm = &case.arm;
        let n = arm.n();
        let mut rng = Rng::new(0x9173);
        for _ in 0..states(case.preset).min(50) {
            let Some(q) = random_q(arm, &mut rng, 0.1) else { continue };
            let qd = random_qd(arm, &mut rng, 1.0);
            let at = || format!("{} q {:?}", case.name, q.as_slice());
            let jp = arm.pitch_jacobian(&q).unwrap();
            let mut num = vec![0.0; n];
            for j in 0..n {
                num[j] = richardson(&mut |h| vec![arm.tool_pitch(&plus(&q, j, h)).unwrap()], 1e-5)[0];
            }
            jp_w.add(rel_err(&jp, &num, 1e-3), at);
            let along = |h: f64| {
                let mut x = q;
                for i in 0..n {
                    x[i] += h * qd[i];
                }
                arm.pitch_jacobian(&x).unwrap().as_slice().to_vec()
            };
            let mut f = along;
            let d = richardson(&mut f, 1e-4);
            jd_w.add(rel_err(&arm.pitch_jacobian_dot(&q, &qd).unwrap(), &d, 1e-3), at);
        }
    }
    jp_w.finish();
    jd_w.finish();
}
