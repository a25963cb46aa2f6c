//! The RK45 (Dormand–Prince 5(4)) and RODAS 4(3) steppers share one
//! step-size controller; these tests pin, to the bit, the steps both took
//! before they shared it: t, the step taken, the proposed next step and y
//! after chosen numbers of steps, and the counters at the end, on
//! non-stiff, stiff, padded, backward, fixed-step and domain-limited
//! problems. Only arithmetic and `powf` (in the controller) enter, so the
//! values depend on nothing but IEEE double arithmetic and the platform's
//! `powf`.

use hydroarm::integrate::{Direction, Dopri5, Event, Ivp, Method, Options, Rodas4, StepError, StepInfo, Stats};
use hydroarm::nalgebra::SVector;

type Rhs<'a, const N: usize> = dyn FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, &'static str> + 'a;

/// What the pinning needs of a stepper.
trait Steps<const N: usize> {
    fn step_r(&mut self, rhs: &mut Rhs<'_, N>) -> Result<StepInfo, StepError<&'static str>>;
    fn state(&self) -> (f64, SVector<f64, N>, Stats);
    /// The proposed next step size, where the stepper tells it (RODAS
    /// does not: NaN).
    fn proposal(&self) -> f64;
}

/// Errors named "outside" are recoverable: the step shrinks.
fn recoverable(e: &&'static str) -> bool {
    *e == "outside"
}

impl<const N: usize> Steps<N> for Dopri5<N> {
    fn step_r(&mut self, rhs: &mut Rhs<'_, N>) -> Result<StepInfo, StepError<&'static str>> {
        let mut rhs = rhs;
        self.step_with(&mut rhs, &mut recoverable)
    }
    fn state(&self) -> (f64, SVector<f64, N>, Stats) {
        (self.t(), *self.y(), self.stats())
    }
    fn proposal(&self) -> f64 {
        self.step_size().unwrap_or(f64::NAN)
    }
}

impl<const N: usize> Steps<N> for Rodas4<N> {
    fn step_r(&mut self, rhs: &mut Rhs<'_, N>) -> Result<StepInfo, StepError<&'static str>> {
        let mut rhs = rhs;
        self.step_with(&mut rhs, &mut recoverable)
    }
    fn state(&self) -> (f64, SVector<f64, N>, Stats) {
        (self.t(), *self.y(), self.stats())
    }
    fn proposal(&self) -> f64 {
        f64::NAN
    }
}

/// A code for how stepping ended (0: still going or finished at the bound).
fn end_code<E>(e: &StepError<E>) -> f64 {
    match e {
        StepError::Finished { .. } => 0.0,
        StepError::Rhs { .. } => 1.0,
        StepError::NonFiniteDerivative { .. } => 2.0,
        StepError::StepUnderflow { .. } => 3.0,
        StepError::MaxSteps { .. } => 4.0,
        StepError::Stiff { .. } => 5.0,
    }
}

/// Steps up to the last checkpoint (or the end): after step n of
/// `checkpoints` records n, t, the step taken, the proposal and y; at the
/// end, the end code, the time of a failure and the counters.
fn record<const N: usize>(st: &mut impl Steps<N>, rhs: &mut Rhs<'_, N>, checkpoints: &[usize]) -> Vec<f64> {
    let mut out = Vec::new();
    let last = checkpoints.iter().copied().max().unwrap_or(0);
    let mut code = 0.0;
    let mut t_fail = f64::NAN;
    for n in 1..=last {
        match st.step_r(rhs) {
            Ok(info) => {
                if checkpoints.contains(&n) {
                    let (t, y, _) = st.state();
                    out.extend([n as f64, t, info.t - info.t_old, st.proposal()]);
                    out.extend(y.iter());
                }
            }
            Err(e) => {
                code = end_code(&e);
                if let StepError::Rhs { t, .. } | StepError::NonFiniteDerivative { t, .. } | StepError::StepUnderflow { t, .. } = e {
                    t_fail = t;
                }
                let (t, y, _) = st.state();
                out.extend([n as f64, t]);
                out.extend(y.iter());
                break;
            }
        }
    }
    let (_, _, s) = st.state();
    out.extend([code, t_fail, s.nfev as f64, s.n_accepted as f64, s.n_rejected as f64]);
    out
}

/// Van der Pol, y'' = μ(1 − y²)y' − y.
fn van_der_pol(mu: f64) -> impl FnMut(f64, &SVector<f64, 2>) -> Result<SVector<f64, 2>, &'static str> {
    move |_t, y| Ok(SVector::<f64, 2>::new(y[1], mu * (1.0 - y[0] * y[0]) * y[1] - y[0]))
}

/// Robertson's chemical kinetics (stiff), padded to 4 with a quadrature
/// ∫ y1 dt that does not feed back.
fn robertson(_t: f64, y: &SVector<f64, 5>) -> Result<SVector<f64, 5>, &'static str> {
    let (a, b, c) = (y[0], y[1], y[2]);
    Ok(SVector::<f64, 5>::new(-0.04 * a + 1e4 * b * c, 0.04 * a - 1e4 * b * c - 3e7 * b * b, 3e7 * b * b, a, 0.0))
}

/// A falling body undefined below the ground (a recoverable error there),
/// and a hard failure once t passes 2.
fn ground(_t: f64, y: &SVector<f64, 2>) -> Result<SVector<f64, 2>, &'static str> {
    if y[0] < -1e-3 {
        Err("outside")
    } else {
        Ok(SVector::<f64, 2>::new(y[1], -9.81))
    }
}

/// The oscillator in a vector of capacity 4 of which 2 are the state.
fn padded_oscillator(_t: f64, y: &SVector<f64, 4>) -> Result<SVector<f64, 4>, &'static str> {
    Ok(SVector::<f64, 4>::new(y[1], -y[0], 0.0, 0.0))
}

/// The logistic equation beside the oscillator.
fn logistic_osc(_t: f64, y: &SVector<f64, 3>) -> Result<SVector<f64, 3>, &'static str> {
    Ok(SVector::<f64, 3>::new(y[0] * (1.0 - y[0]), y[2], -y[1]))
}

fn case_rk45_van_der_pol() -> Vec<f64> {
    let opts = Options::with_tolerances(1e-6, 1e-9);
    let mut st = Dopri5::new(0.0, SVector::<f64, 2>::new(2.0, 0.0), 20.0, &opts).unwrap();
    record(&mut st, &mut van_der_pol(5.0), &[1, 7, 50, 200, 100_000])
}

fn case_rk45_backward_padded() -> Vec<f64> {
    let opts = Options { first_step: Some(0.1), max_step: 0.5, state_len: Some(2), ..Options::with_tolerances(1e-9, 1e-12) };
    let mut st = Dopri5::new(0.0, SVector::<f64, 4>::new(1.0, 0.0, 0.0, 0.0), -10.0, &opts).unwrap();
    record(&mut st, &mut padded_oscillator, &[1, 5, 20, 100_000])
}

fn case_rk45_ground() -> Vec<f64> {
    let opts = Options { first_step: Some(1.0), ..Options::default() };
    let mut st = Dopri5::new(0.0, SVector::<f64, 2>::new(10.0, 0.0), 5.0, &opts).unwrap();
    record(&mut st, &mut ground, &[1, 2, 3, 4, 5, 6, 7, 8, 100_000])
}

fn case_rk45_fixed() -> Vec<f64> {
    let mut st = Dopri5::new(0.0, SVector::<f64, 3>::new(0.1, 1.0, 0.0), 1.0, &Options::fixed(0.07)).unwrap();
    record(&mut st, &mut logistic_osc, &[1, 14, 100])
}

fn case_rk45_underflow() -> Vec<f64> {
    // y' = y² blows up at t = 1: the steps shrink to min_step.
    let opts = Options { min_step: 1e-6, ..Options::with_tolerances(1e-8, 1e-10) };
    let mut st = Dopri5::new(0.0, SVector::<f64, 1>::new(1.0), 2.0, &opts).unwrap();
    record(&mut st, &mut |_t, y: &SVector<f64, 1>| Ok(y.component_mul(y)), &[1, 30, 100_000])
}

fn case_rodas_van_der_pol() -> Vec<f64> {
    let opts = Options { method: Method::Rodas4, ..Options::with_tolerances(1e-6, 1e-9) };
    let mut st = Rodas4::new(0.0, SVector::<f64, 2>::new(2.0, 0.0), 2.0, &opts).unwrap();
    record(&mut st, &mut van_der_pol(1000.0), &[1, 10, 60, 100_000])
}

fn case_rodas_robertson() -> Vec<f64> {
    let opts = Options {
        method: Method::Rodas4,
        state_len: Some(4),
        jacobian_len: Some(3),
        ..Options::with_tolerances(1e-6, 1e-10)
    };
    let mut st = Rodas4::new(0.0, SVector::<f64, 5>::new(1.0, 0.0, 0.0, 0.0, 0.0), 40.0, &opts).unwrap();
    record(&mut st, &mut robertson, &[1, 5, 25, 100_000])
}

fn case_rodas_ground() -> Vec<f64> {
    let opts = Options { method: Method::Rodas4, first_step: Some(1.0), ..Options::default() };
    let mut st = Rodas4::new(0.0, SVector::<f64, 2>::new(10.0, 0.0), 5.0, &opts).unwrap();
    record(&mut st, &mut ground, &[1, 2, 3, 4, 5, 6, 7, 8, 100_000])
}

fn case_rodas_max_steps() -> Vec<f64> {
    let opts = Options { method: Method::Rodas4, max_steps: 12, min_factor: 0.3, max_factor: 4.0, safety: 0.8, ..Options::with_tolerances(1e-9, 1e-12) };
    let mut st = Rodas4::new(0.0, SVector::<f64, 2>::new(2.0, 0.0), 3.0, &opts).unwrap();
    record(&mut st, &mut van_der_pol(3.0), &[1, 6, 12, 13])
}

/// A whole solve with events and output times, both methods: the output,
/// the event times and the counters.
fn case_solve(method: Method) -> Vec<f64> {
    let opts = Options { method, ..Options::with_tolerances(1e-7, 1e-9) };
    let te: Vec<f64> = (0..=20).map(|i| 0.35 * i as f64).collect();
    let sol = Ivp::new(van_der_pol(2.0), (0.0, 7.0), SVector::<f64, 2>::new(2.0, 0.0))
        .options(opts)
        .t_eval(&te)
        .event(Event::component(0, 0.0))
        .event(Event::new(|_t, y: &SVector<f64, 2>| y[1] - 1.0).direction(Direction::Rising).terminal(true))
        .solve()
        .unwrap();
    let mut out = Vec::new();
    for (t, y) in sol.t.iter().zip(&sol.y) {
        out.extend([*t, y[0], y[1]]);
    }
    for h in &sol.events {
        out.extend([h.index as f64, h.t, h.y[0], h.y[1], h.sign as f64]);
    }
    out.extend([sol.status.code() as f64, sol.t_final, sol.nfev as f64, sol.n_accepted as f64, sol.n_rejected as f64]);
    out
}

/// Every case, by name.
fn cases() -> Vec<(&'static str, Vec<f64>)> {
    vec![
        ("rk45_van_der_pol", case_rk45_van_der_pol()),
        ("rk45_backward_padded", case_rk45_backward_padded()),
        ("rk45_ground", case_rk45_ground()),
        ("rk45_fixed", case_rk45_fixed()),
        ("rk45_underflow", case_rk45_underflow()),
        ("rodas_van_der_pol", case_rodas_van_der_pol()),
        ("rodas_robertson", case_rodas_robertson()),
        ("rodas_ground", case_rodas_ground()),
        ("rodas_max_steps", case_rodas_max_steps()),
        ("solve_rk45", case_solve(Method::Rk45)),
        ("solve_rodas", case_solve(Method::Rodas4)),
    ]
}

/// The values of every case as computed before the controller was shared
/// (f64 bit patterns, in the order `record` and `case_solve` push them).
const PINS: &[(&str, &[u64])] = &[
    ("rk45_van_der_pol", &[
        0x3ff0000000000000, 0x3f40603538acf833, 0x3f40603538acf833, 0x3f74784286d83640,
        0x3fffffffbd201a6d, 0xbf505088b3a001b0, 0x401c000000000000, 0x3fb32edd86a69fa6,
        0x3f91542f4ed701b2, 0x3f92b26ba21f066f, 0x3fffefa6aad548b3, 0xbfb70d51b70a9f1a,
        0x4049000000000000, 0x400c31d4f22d3d5b, 0x3fbe10da510d9b00, 0x3fbeae0920033211,
        0x3ff6261568c0910b, 0xbfd187b0de04da5b, 0x4069000000000000, 0x402810061a2d99ea,
        0x3fb14e584eb58380, 0x3fb56ea60c2fdfa0, 0x3fff3cf3426cae76, 0xbfc1a039771d25d8,
        0x4073900000000000, 0x4034000000000000, 0xbff99ee845abdd24, 0x3fc962c7aeb4ca46,
        0x0000000000000000, 0x7ff8000000000000, 0x40a06c0000000000, 0x4073800000000000,
        0x4043000000000000,
    ]),
    ("rk45_backward_padded", &[
        0x3ff0000000000000, 0xbfa12d36ac525c08, 0xbfa12d36ac525c08, 0x3fa0964e6c297289,
        0x3feffb63f758eb9b, 0x3fa12c6387a99424, 0x0000000000000000, 0x0000000000000000,
        0x4014000000000000, 0xbfc7dc975d3235b4, 0xbfa614181f31e4a0, 0x3fa745748cb8f6e5,
        0x3fef7211170a24ea, 0x3fc7b945832866d8, 0x0000000000000000, 0x0000000000000000,
        0x4034000000000000, 0xbff02a0984d03633, 0xbfae308ea1f2f5d0, 0x3fadcc6bd964368d,
        0x3fe1032db1b3cbe1, 0x3feb1a645d92ee3e, 0x0000000000000000, 0x0000000000000000,
        0x4069600000000000, 0xc024000000000000, 0xbfead9ac887c8d03, 0xbfe1689ef5a85580,
        0x0000000000000000, 0x0000000000000000, 0x0000000000000000, 0x7ff8000000000000,
        0x4093fc0000000000, 0x4069400000000000, 0x4026000000000000,
    ]),
    ("rk45_ground", &[
        0x3ff0000000000000, 0x3ff0000000000000, 0x3ff0000000000000, 0x4024000000000000,
        0x40146147ae147ae3, 0xc0239eb851eb851f, 0x4000000000000000, 0x3ff4000000000000,
        0x3fd0000000000000, 0x3fd0000000000000, 0x4002b00000000003, 0xc028866666666667,
        0x4008000000000000, 0x3ff6000000000000, 0x3fc0000000000000, 0x3fc0000000000000,
        0x3fe73f5c28f5c29a, 0xc02afa3d70a3d70b, 0x4010000000000000, 0x3ff6800000000000,
        0x3fa0000000000000, 0x3fa0000000000000, 0x3fd3360000000015, 0xc02b973333333334,
        0x4014000000000000, 0x3ff6c00000000000, 0x3f90000000000000, 0x3f90000000000000,
        0x3fb55b1eb851ebd6, 0xc02be5ae147ae148, 0x4018000000000000, 0x3ff6d00000000000,
        0x3f70000000000000, 0x3f70000000000000, 0x3f9d8d8000000142, 0xc02bf94ccccccccd,
        0x401c000000000000, 0x3ff6d80000000000, 0x3f60000000000000, 0x3f60000000000000,
        0x3f58f4b851eb9940, 0xc02c031c28f5c290, 0x4020000000000000, 0x3ff6d88000000000,
        0x3f20000000000000, 0x3f20000000000000, 0xbf2875928f5b87f0, 0xc02c03b91eb851ec,
        0x403b000000000000, 0x3ff6d8bce3819cd0, 0xbf50624dd2ee6dcc, 0xc02c0403c8e64c24,
        0x3ff0000000000000, 0x3ff6d8bce3819ce0, 0x4073200000000000, 0x403a000000000000,
        0x4049800000000000,
    ]),
    ("rk45_fixed", &[
        0x3ff0000000000000, 0x3fb1eb851eb851ec, 0x3fb1eb851eb851ec, 0x3fb1eb851eb851ec,
        0x3fbb423127ef4cfb, 0x3fefebf013414398, 0xbfb1e7c641e92ce9, 0x402c000000000000,
        0x3fef5c28f5c28f5d, 0x3fb1eb851eb851e8, 0x3fb1eb851eb851ec, 0x3fcd3d09d06a23d1,
        0x3fe1d320f286c3c9, 0xbfea936f3885ed45, 0x4030000000000000, 0x3ff0000000000000,
        0x3fcdb12baa7737b7, 0x3fe14a280f8ce511, 0xbfeaed548ed87fb2, 0x0000000000000000,
        0x7ff8000000000000, 0x4056c00000000000, 0x402e000000000000, 0x0000000000000000,
    ]),
    ("rk45_underflow", &[
        0x3ff0000000000000, 0x3f81d8b9801d247e, 0x3f81d8b9801d247e, 0x3fad6754b62cd1b1,
        0x3ff02401c6384377, 0x403e000000000000, 0x3feac91ad70aecfd, 0x3f8575952d5bc6c0,
        0x3f84298f33af3c31, 0x40188c18514f5187, 0x4066800000000000, 0x3fefffe042c70315,
        0x40f0216f84313fbe, 0x4008000000000000, 0x3fefffe042c70315, 0x4090e80000000000,
        0x4066600000000000, 0x3ff0000000000000,
    ]),
    ("rodas_van_der_pol", &[
        0x3ff0000000000000, 0x3ed4f606aef1e189, 0x3ed4f606aef1e189, 0x7ff8000000000000,
        0x3ffffffffffe4ad3, 0xbee4ce005502c039, 0x4024000000000000, 0x3f404884a16187e6,
        0x3f118a66d886fcfc, 0x7ff8000000000000, 0x3fffffffd54a5662, 0xbf40ed02710a1914,
        0x4041800000000000, 0x4000000000000000, 0x3ffffa895ac388f1, 0xbf45dea0d486e225,
        0x0000000000000000, 0x7ff8000000000000, 0x4073300000000000, 0x4041000000000000,
        0x0000000000000000,
    ]),
    ("rodas_robertson", &[
        0x3ff0000000000000, 0x3eb0c31b38638823, 0x3eb0c31b38638823, 0x7ff8000000000000,
        0x3fefffffea8b624f, 0x3e65749d21e5c365, 0x3d11f74629649d7b, 0x3eb0c31b32c4f842,
        0x0000000000000000, 0x4014000000000000, 0x3f3334ec9c87efb5, 0x3f17e0a79e298f5c,
        0x7ff8000000000000, 0x3fefffe76a600fe3, 0x3ee7c5f5faea6a65, 0x3e99f53ea6a67a23,
        0x3f3334e53bc6fa5f, 0x0000000000000000, 0x4039000000000000, 0x3f68ab76b5bfc214,
        0x3f3326e53a9f1e20, 0x7ff8000000000000, 0x3fefff037766c80d, 0x3f0315dbc1f479f9,
        0x3f16062546044067, 0x3f68ab1559fe773b, 0x0000000000000000, 0x4053800000000000,
        0x4044000000000000, 0x3fe6e80e194d84ba, 0x3ee343721a7b39f1, 0x3fd22fbd4680c19f,
        0x404001632d97d3cd, 0x0000000000000000, 0x0000000000000000, 0x7ff8000000000000,
        0x4088400000000000, 0x4053400000000000, 0x3ff0000000000000,
    ]),
    ("rodas_ground", &[
        0x3ff0000000000000, 0x3ff0000000000000, 0x3ff0000000000000, 0x7ff8000000000000,
        0x40146147ae147ae5, 0xc0239eb851eb851a, 0x4000000000000000, 0x3ff4000000000000,
        0x3fd0000000000000, 0x7ff8000000000000, 0x4002b00000000012, 0xc028866666666661,
        0x4008000000000000, 0x3ff6000000000000, 0x3fc0000000000000, 0x7ff8000000000000,
        0x3fe73f5c28f5c2ee, 0xc02afa3d70a3d705, 0x4010000000000000, 0x3ff6800000000000,
        0x3fa0000000000000, 0x7ff8000000000000, 0x3fd33600000000ca, 0xc02b97333333332e,
        0x4014000000000000, 0x3ff6c00000000000, 0x3f90000000000000, 0x7ff8000000000000,
        0x3fb55b1eb851eec5, 0xc02be5ae147ae143, 0x4018000000000000, 0x3ff6d00000000000,
        0x3f70000000000000, 0x7ff8000000000000, 0x3f9d8d8000000d14, 0xc02bf94cccccccc9,
        0x401c000000000000, 0x3ff6d80000000000, 0x3f60000000000000, 0x7ff8000000000000,
        0x3f58f4b851ec5712, 0xc02c031c28f5c28b, 0x4020000000000000, 0x3ff6d88000000000,
        0x3f20000000000000, 0x7ff8000000000000, 0xbf2875928f5598fd, 0xc02c03b91eb851e7,
        0x403b000000000000, 0x3ff6d8bce3819ce0, 0xbf50624dd2f1306a, 0xc02c0403c8e64c33,
        0x3ff0000000000000, 0x3ff6d8bce3819ce6, 0x4077700000000000, 0x403a000000000000,
        0x4049800000000000,
    ]),
    ("rodas_max_steps", &[
        0x3ff0000000000000, 0x3ed4f606aef1e187, 0x3ed4f606aef1e187, 0x7ff8000000000000,
        0x3ffffffffffe48a5, 0xbee4f5e7ca7d148e, 0x4018000000000000, 0x3f5021f39f3fcee0,
        0x3f3757b05e1b0c94, 0x7ff8000000000000, 0x3ffffffefc816dbb, 0xbf600fb48e1ac1d3,
        0x4028000000000000, 0x3f775a19be6e7e1e, 0x3f4d55f5011e7b10, 0x7ff8000000000000,
        0x3fffffde7e556cc1, 0xbf86c34ae1f30823, 0x402a000000000000, 0x3f775a19be6e7e1e,
        0x3fffffde7e556cc1, 0xbf86c34ae1f30823, 0x4010000000000000, 0x7ff8000000000000,
        0x405b400000000000, 0x4028000000000000, 0x0000000000000000,
    ]),
    ("solve_rk45", &[
        0x0000000000000000, 0x4000000000000000, 0x0000000000000000, 0x3fd6666666666666,
        0x3ffee7c17aab62fc, 0xbfd320abfc72c6ba, 0x3fe6666666666666, 0x3ffd05f9704d0415,
        0xbfd75a7bd766d5ce, 0x3ff0cccccccccccc, 0x3ffad6a5a6518da2, 0xbfdaad3cf364085c,
        0x3ff6666666666666, 0x3ff8522eea4e1c30, 0xbfdf28008bb6dd59, 0x3ffc000000000000,
        0x3ff54fe8380161b0, 0xbfe31c41970eb401, 0x4000cccccccccccc, 0x3ff178d2c42f39fd,
        0xbfe978d1ffae864c, 0x4003999999999999, 0x3fe7fc08d038eef2, 0xbff3857c770a0b31,
        0x4006666666666666, 0x3fc52d04c8baae4f, 0xc0024042bb1229c7, 0x4009333333333333,
        0xbfee1590c423f8c7, 0xc00e8995e77c321c, 0x400c000000000000, 0xbffe70961a0871ec,
        0xbff2d9256cb405d9, 0x400ecccccccccccc, 0xc00019af9bbc3395, 0x3fc25ec3f9dd06b6,
        0x4010cccccccccccc, 0xbffec41c124c033e, 0x3fd466925a2dc09e, 0x4012333333333333,
        0xbffcd2bd757eaad6, 0x3fd7c5fed72b35e2, 0x4013999999999999, 0xbffa9ac36811d705,
        0x3fdb1346eb6d560b, 0x4015000000000000, 0xbff80bc7f211c93e, 0x3fdfb8f41ff4a4cf,
        0x4016666666666666, 0xbff4f925b45eba4f, 0x3fe39500cc7b69f7, 0x4017cccccccccccc,
        0xbff1047e15e8e529, 0x3fea6354e6675ed6, 0x0000000000000000, 0x4006f0ff03ad6ac3,
        0x3c57000000000000, 0xc004eb6e3a19f48d, 0xbff0000000000000, 0x3ff0000000000000,
        0x40187a8dbcb31b5e, 0xbfed1ccf3535884d, 0x3fefffffffffe9ee, 0x3ff0000000000000,
        0x3ff0000000000000, 0x40187a8dbcb31b5e, 0x4086900000000000, 0x405ac00000000000,
        0x402a000000000000,
    ]),
    ("solve_rodas", &[
        0x0000000000000000, 0x4000000000000000, 0x0000000000000000, 0x3fd6666666666666,
        0x3ffee7c17af48802, 0xbfd320ac0291f860, 0x3fe6666666666666, 0x3ffd05f970582722,
        0xbfd75a7bd8f75173, 0x3ff0cccccccccccc, 0x3ffad6a5a6eb1cbb, 0xbfdaad3cf15be411,
        0x3ff6666666666666, 0x3ff8522eea65a6f8, 0xbfdf28007efbc419, 0x3ffc000000000000,
        0x3ff54fe83aa05809, 0xbfe31c418a45a524, 0x4000cccccccccccc, 0x3ff178d2cbff7949,
        0xbfe978d1bedb413c, 0x4003999999999999, 0x3fe7fc08ed8e0db6, 0xbff3857c5a3f8cd5,
        0x4006666666666666, 0x3fc52d052074a93a, 0xc002404290f39208, 0x4009333333333333,
        0xbfee1590d6c15a8a, 0xc00e8995e300bcab, 0x400c000000000000, 0xbffe7096240e55b6,
        0xbff2d9254bf0caf9, 0x400ecccccccccccc, 0xc00019afa00b2665, 0x3fc25ec42320c7a3,
        0x4010cccccccccccc, 0xbffec41c1b669e68, 0x3fd4669270b0fd32, 0x4012333333333333,
        0xbffcd2bd7fcc6b6b, 0x3fd7c5fee920097e, 0x4013999999999999, 0xbffa9ac37394d3d1,
        0x3fdb1346edfd4bcd, 0x4015000000000000, 0xbff80bc7fbee09fd, 0x3fdfb8f407904382,
        0x4016666666666666, 0xbff4f925c0022300, 0x3fe39500b48b82eb, 0x4017cccccccccccc,
        0xbff1047e29838676, 0x3fea6354b4142b65, 0x0000000000000000, 0x4006f0ff02d9a742,
        0x3c20000000000000, 0xc004eb6e45ab0d5b, 0xbff0000000000000, 0x3ff0000000000000,
        0x40187a8dc61eb381, 0xbfed1ccf2391968e, 0x3fefffffffffe9ef, 0x3ff0000000000000,
        0x3ff0000000000000, 0x40187a8dc61eb381, 0x40a5040000000000, 0x4072800000000000,
        0x4014000000000000,
    ]),
];

/// Every step sequence is the one taken before, to the bit: the same
/// times, step sizes, proposals, states, statuses and counters.
#[test]
fn steps_are_unchanged_to_the_bit() {
    let cases = cases();
    assert_eq!(cases.len(), PINS.len());
    for ((name, got), (pin_name, pinned)) in cases.iter().zip(PINS) {
        assert_eq!(name, pin_name);
        assert_eq!(got.len(), pinned.len(), "{name}: {} values, pinned {}", got.len(), pinned.len());
        for (i, (g, &p)) in got.iter().zip(pinned.iter()).enumerate() {
            assert!(g.to_bits() == p, "{name}[{i}]: {g:e} vs pinned {:e}", f64::from_bits(p));
        }
    }
}

// ------------------------------------------- the two simulations' options

use hydroarm::simulate::{SimOptions, SimStatus};
use hydroarm::{Arm, Command, Coords, Error, HState, ValveSimOptions};

/// The paper's arm at rest mid-stroke, held by its gravity forces
/// (force-driven) or by closed valves at the holding pressures
/// (valve-driven).
fn paper_runs() -> (Arm, Coords, Coords, HState) {
    let arm = Arm::preset("my-hoan-2019").unwrap();
    let (q0, qd0) = (Coords::from([0.0, 0.15, 0.2]), Coords::from([0.0; 3]));
    let hold = arm.hydraulic_inverse_dynamics(&q0, &[0.0; 3], &[0.0; 3]).unwrap();
    let y0 = arm.hydraulic_state(q0.as_slice(), &[0.0; 3], hold.p_a(), hold.p_b(), None).unwrap();
    (arm, q0, qd0, y0)
}

fn closed(_t: f64, _q: &Coords, _qd: &Coords, _pa: &[f64], _pb: &[f64]) -> Result<Command, Error> {
    Ok(Command::closed(2))
}

/// Both option types carry the integrator's options whole: a step budget,
/// the method and the tolerances set the same way act the same way in both
/// simulations (before, the valve-driven one had only rtol, max_step and
/// max_steps of them).
#[test]
fn both_simulations_take_the_integrator_options_whole() {
    let (arm, q0, qd0, y0) = paper_runs();
    let hold = |_t: f64, q: &Coords, _qd: &Coords| arm.gravity(q);
    for method in [Method::Rk45, Method::Rodas4] {
        let mut force = SimOptions::with_tolerances(1e-9, 1e-11).method(method);
        force.integrator.max_steps = 3;
        let mut valve = ValveSimOptions::with_tolerances(1e-9, 1e-11).method(method);
        valve.integrator.max_steps = 3;
        assert_eq!((force.integrator.rtol, valve.integrator.rtol), (1e-9, 1e-9));
        let a = arm.simulate(hold, (0.0, 1.0), &q0, &qd0, &force).unwrap();
        let b = arm.simulate_valves(closed, (0.0, 1.0), &y0, &valve).unwrap();
        for (status, n) in [(&a.status, a.n_accepted), (&b.status, b.n_accepted)] {
            assert!(matches!(status, SimStatus::MaxStepsExceeded { max_steps: 3, .. }), "{method:?}: {status}");
            assert_eq!(n, 3, "{method:?}");
        }
        // An option the valve-driven run could not take before: the first
        // step, here larger than the whole budget's reach otherwise.
        valve.integrator.max_steps = 1;
        valve.integrator.first_step = Some(1e-7);
        let c = arm.simulate_valves(closed, (0.0, 1.0), &y0, &valve).unwrap();
        assert!(c.t_final <= 1e-7 && c.t_final > 0.0, "{method:?}: {}", c.t_final);
    }
}

/// Bad group tolerances and unknown terminal names are errors that name
/// the bad value (and, for a name, every known one), in both simulations.
#[test]
fn bad_simulation_options_are_named() {
    let (arm, q0, qd0, y0) = paper_runs();
    let hold = |_t: f64, q: &Coords, _qd: &Coords| arm.gravity(q);
    for (field, value) in [("atol_p", -1.0), ("atol_e", f64::NAN), ("atol_p", f64::INFINITY)] {
        let mut o = ValveSimOptions::default();
        if field == "atol_p" { o.atol_p = value } else { o.atol_e = value }
        match arm.simulate_valves(closed, (0.0, 1.0), &y0, &o) {
            Err(Error::InvalidOption { name, value: v, .. }) => {
                assert_eq!(name, field);
                assert!(v.to_bits() == value.to_bits(), "{v}");
            }
            other => panic!("{field} = {value}: {:?}", other.map(|s| s.status)),
        }
    }
    let force = SimOptions::default().terminal("d9_min");
    match arm.simulate(hold, (0.0, 1.0), &q0, &qd0, &force) {
        Err(Error::UnknownName { kind: "limit", name, known }) => {
            assert_eq!(name, "d9_min");
            assert_eq!(known, arm.limit_names().join(", "));
        }
        other => panic!("{:?}", other.map(|s| s.status)),
    }
    let valve = ValveSimOptions::default().terminal("d9_a_relief");
    match arm.simulate_valves(closed, (0.0, 1.0), &y0, &valve) {
        Err(Error::UnknownName { kind: "event", name, known }) => {
            assert_eq!(name, "d9_a_relief");
            assert_eq!(known, arm.valve_event_names().join(", "));
        }
        other => panic!("{:?}", other.map(|s| s.status)),
    }
}
