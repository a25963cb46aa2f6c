use hydroarm::{Arm, Vector3};

#[test]
fn model_check_values() {
    let arm = Arm::default();
    let cl = arm.closure(&Vector3::new(0.0, 0.1, 0.1)).unwrap();
    let deg = cl.z.map(f64::to_degrees);
    assert!(deg[0].abs() < 1e-12, "{deg}");
    assert!((deg[1] - 36.869_897_645_844_02).abs() < 1e-9, "{deg}");
    assert!((deg[2] - 149.246).abs() < 5e-4, "{deg}");
    assert!((deg[3] - 125.100).abs() < 5e-4, "{deg}");
    let e = arm.ee_position(&Vector3::new(0.0, 0.1, 0.1)).unwrap();
    let ep = hydroarm::paper::ik_path(0.0);
    assert!((e - ep).norm() < 1e-12, "{e} vs {ep}");
}

#[test]
fn fk_of_paper_inputs_is_the_papers_closed_form_path() {
    let arm = Arm::default();
    let mut worst: f64 = 0.0;
    for k in 0..=1000 {
        let t = k as f64 * 0.01;
        let (q, _, _) = hydroarm::paper::fk_inputs(t);
        let e = arm.ee_position(&q).unwrap();
        worst = worst.max((e - hydroarm::paper::ik_path(t)).norm());
    }
    assert!(worst < 1e-12, "worst |E_fk - E_paper| = {worst}");
}
