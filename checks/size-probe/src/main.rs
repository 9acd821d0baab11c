//! Firmware-like size probe: the whole gait engine on a Cortex-M4F.
//!
//! `black_box` keeps the inputs opaque so that the optimiser cannot fold
//! the tick away; nothing else is linked in (no runtime, no formatting).
#![no_std]
#![no_main]

use core::hint::black_box;
use gait_core::{BodyCommand, EngineConfig, GaitEngine, Inputs};

/// Reset entry point: build the engine, then tick it forever.
#[unsafe(export_name = "_start")]
pub extern "C" fn start() -> ! {
    let Ok(mut engine) = GaitEngine::new(black_box(EngineConfig::default())) else {
        loop {}
    };
    loop {
        let command = BodyCommand {
            vx_m_s: black_box(0.05),
            vy_m_s: black_box(0.0),
            yaw_rate_rad_s: black_box(0.1),
        };
        let inputs = Inputs::with_contacts(command, black_box([true; 6]));
        if let Ok(out) = engine.tick(black_box(0.01), &inputs) {
            black_box(out.joint_angles_rad);
        }
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
