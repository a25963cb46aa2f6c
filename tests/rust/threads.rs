//! Thread safety: `Arm` and the result types are `Send + Sync`, and threads
//! that share one arm and call the dynamics at once get bit-for-bit the
//! results of serial calls.
use crate::common::{random_q, Rng};
use hydroarm::{Arm, Closure, Error, Params, Projected, Vector3};
use std::sync::Arc;

const fn assert_send_sync<T: Send + Sync>() {}
// Checked at compile time: this module does not build if any is not.
const _: () = {
    assert_send_sync::<Arm>();
    assert_send_sync::<Params>();
    assert_send_sync::<Closure>();
    assert_send_sync::<Projected>();
    assert_send_sync::<Error>();
};

/// Everything one state gives, as raw bits (so that equality is exact and
/// a NaN would compare equal to itself, not hide a difference).
fn evaluate(arm: &Arm, q: &Vector3, qd: &Vector3, qdd: &Vector3, tau: &Vector3) -> Vec<u64> {
    let mut out = Vec::with_capacity(40);
    let mut put = |v: &[f64]| out.extend(v.iter().map(|x| x.to_bits()));
    put(arm.inverse_dynamics(q, qd, qdd).unwrap().as_slice());
    put(arm.forward_dynamics(q, qd, tau).unwrap().as_slice());
    put(arm.mass_matrix(q).unwrap().as_slice());
    put(arm.coriolis(q, qd).unwrap().as_slice());
    put(arm.constraint_forces(q, qd, qdd).unwrap().as_slice());
    let e = arm.energy(q, qd).unwrap();
    put(&[e.kinetic, e.potential, e.total]);
    put(arm.ee_acceleration(q, qd, qdd).unwrap().as_slice());
    out
}

fn states(arm: &Arm, n: usize) -> Vec<[Vector3; 4]> {
    let mut rng = Rng::new(0x5eed);
    (0..n)
        .map(|_| {
            let q = random_q(arm, &mut rng, 0.02);
            let v = |rng: &mut Rng, s: f64| Vector3::new(rng.uniform(-s, s), rng.uniform(-s, s) * 0.2, rng.uniform(-s, s) * 0.2);
            let (qd, qdd) = (v(&mut rng, 1.0), v(&mut rng, 3.0));
            let tau = Vector3::new(rng.uniform(-5.0, 5.0), rng.uniform(0.0, 2000.0), rng.uniform(0.0, 2000.0));
            [q, qd, qdd, tau]
        })
        .collect()
}

#[test]
fn threads_sharing_an_arm_get_the_serial_results() {
    let arm = Arc::new(Arm::default());
    let states = Arc::new(states(&arm, 2000));
    let serial: Vec<Vec<u64>> = states.iter().map(|[q, qd, qdd, tau]| evaluate(&arm, q, qd, qdd, tau)).collect();
    // Each thread walks the states from a different offset, so that the
    // threads are in different parts of the work at any moment.
    let threads = 4;
    let handles: Vec<_> = (0..threads)
        .map(|t| {
            let (arm, states) = (Arc::clone(&arm), Arc::clone(&states));
            std::thread::spawn(move || {
                let n = states.len();
                let mut got = vec![Vec::new(); n];
                for round in 0..3 {
                    for k in 0..n {
                        let i = (k + t * n / threads + round * 7) % n;
                        let [q, qd, qdd, tau] = &states[i];
                        got[i] = evaluate(&arm, q, qd, qdd, tau);
                    }
                }
                got
            })
        })
        .collect();
    for (t, h) in handles.into_iter().enumerate() {
        let got = h.join().expect("a thread panicked");
        for (i, (g, s)) in got.iter().zip(&serial).enumerate() {
            assert_eq!(g, s, "thread {t}, state {i}: results differ from the serial ones");
        }
    }
}

#[test]
fn scoped_threads_borrowing_an_arm_and_its_closures() {
    let arm = Arm::default();
    let states = states(&arm, 500);
    let closures: Vec<Closure> = states.iter().map(|s| arm.closure(&s[0]).unwrap()).collect();
    let serial: Vec<u64> = closures.iter().zip(&states).flat_map(|(c, s)| c.z_acceleration(&s[1], &s[2]).unwrap().iter().map(|x| x.to_bits()).collect::<Vec<_>>()).collect();
    std::thread::scope(|scope| {
        let hs: Vec<_> = (0..3)
            .map(|_| {
                scope.spawn(|| {
                    closures.iter().zip(&states).flat_map(|(c, s)| c.z_acceleration(&s[1], &s[2]).unwrap().iter().map(|x| x.to_bits()).collect::<Vec<_>>()).collect::<Vec<u64>>()
                })
            })
            .collect();
        for h in hs {
            assert_eq!(h.join().unwrap(), serial);
        }
    });
}
