//! The walker's sensors: foot loads averaged over the control period, the
//! sensed-contact threshold relative to body weight, and the servos'
//! mechanical work behind the cost of transport.

use gait_core::{BodyCommand, Gait};
use sim_rapier::{SimError, Walker, WalkerConfig};

/// Standing (the physics stepped with the joint targets held, no gait
/// ticks: at a zero command gait-core steps in place), the feet's loads
/// averaged over a control period add up to the body weight within 2 %, and
/// the servos do almost no work.
#[test]
fn standing_feet_carry_the_weight() {
    let mut w = Walker::hexapod(Gait::tripod()).unwrap();
    let sim = w.sim_mut();
    for _ in 0..480 {
        sim.step().unwrap();
    }
    sim.take_mean_foot_forces_n();
    let e0 = sim.mechanical_energy_j();
    let mut e_periods = 0.0;
    for k in 0..240 {
        sim.step().unwrap();
        if k % 2 == 1 && k < 239 {
            sim.take_mean_foot_forces_n();
        }
    }
    e_periods += sim.mechanical_energy_j() - e0;
    sim.take_mean_foot_forces_n();
    for _ in 0..2 {
        sim.step().unwrap();
    }
    let forces = sim.take_mean_foot_forces_n();
    let total: f32 = forces.iter().sum();
    let weight = sim.total_mass_kg() * 9.81;
    assert!(
        (total / weight - 1.0).abs() < 0.02,
        "{forces:?}: {total} N vs weight {weight} N"
    );
    assert!(e_periods < 0.01, "{e_periods} J in 1 s of standing");
}

/// While walking, the walker's foot loads are the load cells' reading: a
/// foot is sensed down exactly when its load exceeds a tenth of its share of
/// the weight, and over the walk the six carry the body's weight (within
/// 5 %: the feet also push it along).
#[test]
fn walking_foot_loads_carry_the_weight_and_decide_the_sensed_contacts() {
    let mut w = Walker::hexapod(Gait::tripod()).unwrap();
    let weight_n = w.sim().total_mass_kg() * 9.81;
    let threshold_n = 0.1 * weight_n / 6.0;
    let command = BodyCommand::new(0.15, 0.0, 0.0).unwrap();
    let (mut total_n, mut ticks) = (0.0f64, 0u32);
    for tick in 0..360 {
        w.tick(command).unwrap();
        let loads = w.foot_loads_n();
        assert_eq!(w.sensed_contacts(), loads.map(|f| f > threshold_n));
        if tick >= 60 {
            total_n += f64::from(loads.iter().sum::<f32>());
            ticks += 1;
        }
    }
    let mean_n = total_n / f64::from(ticks);
    assert!(
        (mean_n / f64::from(weight_n) - 1.0).abs() < 0.05,
        "{mean_n} N against {weight_n} N"
    );
}

/// Walking costs work: the mechanical cost of transport of the default
/// tripod walk is between 1 and 4 (measured 2.11; a plausibility bound, not
/// a literature figure: published robot CoTs are mostly electrical), and
/// `None` before the body has moved.
#[test]
fn cost_of_transport_of_a_walk() {
    let w = Walker::hexapod(Gait::tripod()).unwrap();
    assert_eq!(w.summary().cost_of_transport, None);
    let mut walk = Walker::hexapod(Gait::tripod()).unwrap();
    walk.run(BodyCommand::new(0.15, 0.0, 0.0).unwrap(), 10.0)
        .unwrap();
    let s = walk.summary();
    let cot = s.cost_of_transport.unwrap();
    assert!((1.0..4.0).contains(&cot), "cost of transport {cot}");
    let weight = f64::from(walk.sim().total_mass_kg()) * 9.81;
    assert!((s.mechanical_energy_j / (weight * s.path_length_m) - cot).abs() < 1e-9);
}

#[test]
fn a_contact_load_fraction_outside_0_to_1_is_an_error() {
    for bad in [-0.1, 1.5, f32::NAN] {
        let config = WalkerConfig {
            contact_load_fraction: bad,
            ..WalkerConfig::default()
        };
        let r = Walker::new(sim_rapier::RobotDescription::hexapod().unwrap(), config);
        assert!(
            matches!(
                r,
                Err(SimError::BadParameter {
                    name: "contact_load_fraction",
                    ..
                })
            ),
            "{bad}"
        );
    }
}
