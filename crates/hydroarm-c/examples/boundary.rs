//! The cost of the C boundary: inverse and forward dynamics of every preset
//! called through the C ABI (`hydroarm_inverse_dynamics`, taken as a
//! function pointer through `black_box`, so the call is an opaque indirect
//! call as from C, with the argument checks and the panic guard) against
//! the Rust call `Arm::inverse_dynamics` on the same states, in one run:
//! best of 9 rounds of 200 000 calls, ns per call. Every input of the Rust
//! call goes through `black_box` too: a C caller's arrays are opaque to the
//! library, and a Rust loop whose q̇ and q̈ the compiler can see hoists
//! their checks out of the loop, which is not a cost of the boundary.
//!
//!     cargo run --release -p hydroarm-c --example boundary

use hydroarm::{Arm, Coords};
use hydroarm_c::{hydroarm_arm_free, hydroarm_arm_from_preset, hydroarm_forward_dynamics, hydroarm_inverse_dynamics, HydroarmArm, HydroarmStatus};
use std::ffi::CString;
use std::hint::black_box;
use std::time::Instant;

type Call = unsafe extern "C" fn(*const HydroarmArm, *const f64, usize, *const f64, usize, *const f64, usize, *mut f64, usize) -> HydroarmStatus;

fn best(n: usize, mut f: impl FnMut(usize)) -> f64 {
    let mut b = f64::INFINITY;
    for _ in 0..9 {
        let t = Instant::now();
        for i in 0..n {
            f(i);
        }
        b = b.min(t.elapsed().as_nanos() as f64 / n as f64);
    }
    b
}

fn main() {
    const N: usize = 200_000;
    println!("{:18} {:>9} {:>9} {:>9} {:>9}", "ns per call", "ID Rust", "ID C", "FD Rust", "FD C");
    for name in hydroarm::presets::NAMES {
        let arm = Arm::preset(name).unwrap();
        let n = arm.n();
        // 64 states inside the travel (as the core's benches draw them).
        let mut qs = Vec::new();
        for j in 0..64 {
            let mut q = Coords::zeros(n);
            for i in 0..n {
                let (lo, hi) = arm.coordinate_limits(i).unwrap();
                let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (-1.0, 1.0) };
                q[i] = lo + (hi - lo) * (0.35 + 0.3 * (((j * 7 + i * 3) % 17) as f64 / 17.0));
            }
            if arm.inverse_dynamics(&q, &Coords::zeros(n), &Coords::zeros(n)).is_ok() {
                qs.push(q);
            }
        }
        let m = qs.len();
        let qd: Vec<f64> = (0..n).map(|i| 0.01 * (i as f64 + 1.0)).collect();
        let tau = arm.inverse_dynamics(&qs[0], &qd, &qd).unwrap();
        let c_name = CString::new(name).unwrap();
        let mut h: *mut HydroarmArm = std::ptr::null_mut();
        // SAFETY: a valid C string and an out-pointer to a local.
        assert_eq!(unsafe { hydroarm_arm_from_preset(c_name.as_ptr(), &mut h) } as i32, 0);
        let id_c: Call = black_box(hydroarm_inverse_dynamics);
        let fd_c: Call = black_box(hydroarm_forward_dynamics);
        let mut out = vec![0.0; n];
        let id_rust = best(N, |i| {
            black_box(arm.inverse_dynamics(black_box(&qs[i % m]), black_box(&qd), black_box(&qd))).unwrap();
        });
        let id_ffi = best(N, |i| {
            let q = black_box(&qs[i % m]);
            // SAFETY: a live handle, arrays of the lengths given.
            let s = unsafe { id_c(h, q.as_slice().as_ptr(), n, qd.as_ptr(), n, qd.as_ptr(), n, out.as_mut_ptr(), n) };
            assert_eq!(s as i32, 0);
            black_box(&out);
        });
        let fd_rust = best(N, |i| {
            black_box(arm.forward_dynamics(black_box(&qs[i % m]), black_box(&qd), black_box(&tau))).unwrap();
        });
        let fd_ffi = best(N, |i| {
            let q = black_box(&qs[i % m]);
            // SAFETY: as above.
            let s = unsafe { fd_c(h, q.as_slice().as_ptr(), n, qd.as_ptr(), n, tau.as_slice().as_ptr(), n, out.as_mut_ptr(), n) };
            assert_eq!(s as i32, 0);
            black_box(&out);
        });
        println!("{name:18} {id_rust:9.1} {id_ffi:9.1} {fd_rust:9.1} {fd_ffi:9.1}");
        // SAFETY: the handle made above, freed once.
        unsafe { hydroarm_arm_free(h) };
    }
}
