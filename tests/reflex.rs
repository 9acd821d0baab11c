//! The escape reflex through the facade: the paper's experiment 1 end to end
//! (network -> turn -> kinematic escape), and the data the reflex example prints.

use hexapod::snn::escape::{
    EscapeConfig, EscapeLoopConfig, EscapeNetwork, KinematicBody, Pose2, TurnMapping,
    benchmark_strikes_deg, heading_after_turn_rad, run_escape, stimulus_angle_deg,
};

#[test]
fn paper_angle_convention_through_the_facade() {
    // Robot facing north: a toad to the south strikes from 0 deg, one to the east from +90.
    let north = Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
    assert!(stimulus_angle_deg(north, [0.0, -1.0]).unwrap().abs() < 1e-9);
    assert!((stimulus_angle_deg(north, [1.0, 0.0]).unwrap() - 90.0).abs() < 1e-9);
    // A +90 deg pivot turns the robot to face east (+x).
    assert!(
        heading_after_turn_rad(north.heading_rad, 90.0)
            .unwrap()
            .abs()
            < 1e-12
    );
}

#[test]
fn reflex_predictions_cover_the_39_strikes_and_escape_works() {
    let mut net = EscapeNetwork::build(&EscapeConfig::default()).unwrap();
    let eval = net.evaluate(&benchmark_strikes_deg()).unwrap();
    let strikes: Vec<f64> = eval.predictions.iter().map(|p| p.strike_deg).collect();
    assert_eq!(strikes.first(), Some(&-171.0));
    assert_eq!(strikes.last(), Some(&171.0));
    assert_eq!(strikes.len(), 39);
    assert!(eval.mae_deg < 2.0);
    // The paper's five iterations from a toad behind and to the right.
    let mut body = KinematicBody::new(Pose2::new(0.0, 0.0, 0.0), 0.0, 0.5, 0.3).unwrap();
    let trace = run_escape(
        &mut body,
        &mut net,
        [-0.2, -0.1],
        &EscapeLoopConfig::default(),
    )
    .unwrap();
    let path = trace.path_m();
    assert_eq!(path.len(), 6);
    let d = |p: [f64; 2]| (p[0] + 0.2).hypot(p[1] + 0.1);
    assert!(path.windows(2).all(|w| d(w[1]) > d(w[0])), "{path:?}");
    // The ideal mapping agrees with the network's turn within a few degrees.
    let first = trace.iterations[0];
    let ideal = TurnMapping::DirectlyAway
        .expected_turn_deg(first.stimulus_deg)
        .unwrap();
    assert!(
        (first.turn_deg - ideal).abs() < 6.0,
        "{} vs {ideal}",
        first.turn_deg
    );
}
