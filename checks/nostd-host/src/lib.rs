//! Fails to build if gait-core links std: std brings its own `panic_impl`
//! lang item, which collides with the handler below.
#![no_std]

use gait_core::{BodyCommand, EngineConfig, GaitEngine, Inputs};

/// Ticks a default engine `n` times; returns the sum of all joint targets
/// (so the code is kept), or NaN on an error.
#[unsafe(no_mangle)]
pub extern "C" fn gait_core_nostd_check(n: u32) -> f32 {
    let Ok(mut engine) = GaitEngine::new(EngineConfig::default()) else {
        return f32::NAN;
    };
    let walk = Inputs::open_loop(BodyCommand { vx_m_s: 0.05, vy_m_s: 0.0, yaw_rate_rad_s: 0.1 });
    let mut sum = 0.0;
    for _ in 0..n {
        match engine.tick(0.01, &walk) {
            Ok(out) => sum += out.joint_angles_rad.iter().flatten().sum::<f32>(),
            Err(_) => return f32::NAN,
        }
    }
    sum
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
