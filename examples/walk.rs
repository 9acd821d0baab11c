//! The physical hexapod walking in rapier3d under gait-core's closed loop.
//!
//! ```sh
//! cargo run --release --example walk -- --gait tripod --seconds 10 --json
//! cargo run --release --example walk -- --gait wave --yaw-rate 0.3 --mcap /tmp/walk.mcap
//! cargo run --release --example walk -- --fast --json     # WalkerConfig::fast(): dt 1/60
//! cargo run --release --example walk -- --balanced --json # dt 1/60 in two substeps
//! cargo run --release --example walk -- --disable-leg RM --json  # on five legs
//! cargo run --release --example walk -- --gait wave --load-sharing 0 --json
//! cargo run --release --example walk -- --topology impulse --armature-kg-m2 0 --solver-iterations 16
//! ```
//!
//! Prints the run's metrics (distance, speed, heading, height, roll/pitch, falls,
//! measured duty factor per leg, stability margin) with `physics_steps`, `dt`,
//! `wall_seconds` and `cpu_seconds` (process CPU time) of the simulation loop.

#[macro_use]
#[path = "common/stdout.rs"]
mod stdout;

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Parser;
use cpu_time::ProcessTime;
use gait_core::{BodyCommand, GaitKind, GaitMode, Leg};
use sim_rapier::{McapLog, RobotDescription, SimError, Summary, Topology, Walker, WalkerConfig};

/// Command-line arguments.
#[derive(Debug, Parser)]
#[command(about = "Walk the simulated hexapod and print the run's metrics")]
struct Args {
    /// Gait: tripod, tetrapod (ripple) or wave.
    #[arg(long, default_value = "tripod")]
    gait: String,
    /// Simulated seconds (finite, at least half a control tick). The ground is
    /// sized to fit: half its side is max(50 m, seconds x the speed limit + 10 m),
    /// at most 10 km.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    seconds: f64,
    /// Forward speed command, m/s.
    #[arg(long, default_value_t = 0.15)]
    vx: f32,
    /// Yaw-rate command, rad/s (positive = counter-clockwise), within gait-core's
    /// limit (0.6 rad/s by default; beyond it is an error, not a clamp).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    yaw_rate: f32,
    /// Start from `WalkerConfig::fast()` (dt 1/60, one solver iteration) instead of the default.
    #[arg(long)]
    fast: bool,
    /// Start from `WalkerConfig::balanced()` (dt 1/60 in two solver iterations: every
    /// gait's duty factor within 0.05 of nominal at about 100x real time).
    #[arg(long, conflicts_with = "fast")]
    balanced: bool,
    /// Physics time step, seconds (default: the configuration's). This and
    /// `--solver-iterations` retime the configuration with `SimConfig::with_dt`: the servo
    /// damping keeps its effective value, a substep above 1/480 s gets 8 velocity passes,
    /// and a substep too coarse to compensate is an error.
    #[arg(long)]
    dt: Option<f32>,
    /// Physics steps per control tick (default: the configuration's).
    #[arg(long)]
    steps_per_control: Option<u32>,
    /// Solver iterations per physics step, 1 to 64 (default: the configuration's).
    #[arg(long)]
    solver_iterations: Option<usize>,
    /// Velocity passes per solver iteration, 1 to 64 (default: the configuration's,
    /// after `--dt` and `--solver-iterations` have set it)
    #[arg(long)]
    velocity_iterations: Option<usize>,
    /// Joint armature of the 18 servos, kg·m² (default: the configuration's,
    /// `sim_rapier::SERVO_ARMATURE_KG_M2`; 0 turns it off).
    #[arg(long)]
    armature_kg_m2: Option<f32>,
    /// How rapier builds the robot: single (one multibody, the default), legs (one
    /// multibody per leg) or impulse (impulse joints throughout; rapier gives those no
    /// armature, so it needs `--armature-kg-m2 0`, and about 16 solver iterations to
    /// walk as the multibody does: docs/performance/topologies.md).
    #[arg(long)]
    topology: Option<String>,
    /// Sensed contact threshold as a fraction of a foot's share of the body weight
    /// (default: the configuration's).
    #[arg(long)]
    contact_load_fraction: Option<f32>,
    /// gait-core's load sharing over the stance feet from the sensed foot loads, m/s per
    /// newton (`EngineConfig::load_sharing_m_s_n`; the walker's presets use 0.0005, which
    /// loads the wave's hind legs; 0 turns it off).
    #[arg(long)]
    load_sharing: Option<f32>,
    /// A URDF other than assets/hexapod.urdf (joints named by the convention).
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// Write an MCAP log here.
    #[arg(long)]
    mcap: Option<PathBuf>,
    /// Write the 18 joint targets of every control tick as CSV here (for peer simulators).
    #[arg(long)]
    export_targets: Option<PathBuf>,
    /// Disable this leg (LH, RH, LM, RM, LF or RF) from the start: it is held
    /// up and the other five walk the five-leg gait.
    #[arg(long)]
    disable_leg: Option<String>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// Errors of the example.
type BoxError = Box<dyn std::error::Error>;

/// Runs the example; an error is printed as its message with exit status 1.
fn main() -> std::process::ExitCode {
    stdout::exit_code(run())
}

fn run() -> Result<(), BoxError> {
    let args = Args::parse();
    let kind =
        GaitKind::from_name(&args.gait).ok_or_else(|| format!("unknown gait `{}`", args.gait))?;
    let mut walker = walker_from(&args, kind)?;
    let command = BodyCommand::new(args.vx, 0.0, args.yaw_rate)?;
    // Checked before the run (and the log) starts.
    walker.ticks_in(args.seconds)?;
    walker.config().engine.limits.check(&command)?;
    let start = Instant::now();
    let cpu_start = ProcessTime::now();
    let result = if let Some(path) = &args.export_targets {
        run_exporting_targets(&mut walker, command, args.seconds, path)?
    } else {
        walker.run(command, args.seconds)
    };
    let wall_seconds = start.elapsed().as_secs_f64();
    let cpu_seconds = cpu_start.elapsed().as_secs_f64();
    // Finish the log even if the run failed, so the file stays readable.
    walker.finish_log()?;
    result?;
    let mut summary = walker.summary();
    summary.wall_seconds = wall_seconds;
    summary.cpu_seconds = cpu_seconds;
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print_summary(kind, &summary);
    }
    Ok(())
}

/// The walker the arguments describe: robot, configuration overrides, gait and log.
fn walker_from(args: &Args, kind: GaitKind) -> Result<Walker, BoxError> {
    let desc = match &args.urdf {
        Some(p) => RobotDescription::from_urdf_file(p, Default::default())?,
        None => RobotDescription::hexapod()?,
    };
    let mut config = if args.fast {
        WalkerConfig::fast()
    } else if args.balanced {
        WalkerConfig::balanced()
    } else {
        WalkerConfig::default()
    };
    config.engine.mode = GaitMode::Fixed(kind.gait());
    config.sim = config.sim.retimed(args.dt, args.solver_iterations)?;
    if let Some(v) = args.velocity_iterations {
        config.sim.velocity_iterations = v;
    }
    if let Some(a) = args.armature_kg_m2 {
        config.sim.servo.armature_kg_m2 = a;
    }
    if let Some(name) = &args.topology {
        config.sim.topology = Topology::from_name(name)
            .ok_or_else(|| format!("unknown topology `{name}`: single, legs or impulse"))?;
    }
    if let Some(f) = args.contact_load_fraction {
        config.contact_load_fraction = f;
    }
    if let Some(g) = args.load_sharing {
        config.engine.load_sharing_m_s_n = g;
    }
    if let Some(n) = args.steps_per_control {
        config.physics_steps_per_control = n;
    }
    // Enough ground for the whole run at the speed limit (NaN seconds keep the
    // default; the run then rejects them).
    let reach_m = args.seconds as f32 * config.engine.limits.max_speed_m_s + 10.0;
    config.sim.ground_half_extent_m = reach_m
        .max(config.sim.ground_half_extent_m)
        .min(sim_rapier::MAX_GROUND_HALF_EXTENT_M);
    let mut walker = Walker::new(desc, config)?;
    if let Some(name) = &args.disable_leg {
        let leg = Leg::from_name(name)
            .ok_or_else(|| format!("unknown leg `{name}`: one of LH, RH, LM, RM, LF, RF"))?;
        walker.disable_leg(leg)?;
    }
    if let Some(path) = &args.mcap {
        walker.attach_log(McapLog::create(path, 30.0)?);
    }
    Ok(walker)
}

/// Runs tick by tick for `seconds`, writing each tick's 18 joint targets to the CSV
/// file `path` as it goes (also the ticks before a failure). The outer error is the
/// file's, the inner one the run's.
fn run_exporting_targets(
    walker: &mut Walker,
    command: BodyCommand,
    seconds: f64,
    path: &Path,
) -> Result<Result<(), SimError>, BoxError> {
    let cannot_write = |e: std::io::Error| format!("cannot write {}: {e}", path.display());
    let mut csv = BufWriter::new(File::create(path).map_err(cannot_write)?);
    let mut header = String::from("t_s");
    for leg in ["lh", "rh", "lm", "rm", "lf", "rf"] {
        for joint in ["coxa", "femur", "tibia"] {
            header += &format!(",{leg}_{joint}_joint");
        }
    }
    writeln!(csv, "{header}").map_err(cannot_write)?;
    let ticks = walker.ticks_in(seconds)?;
    let mut result = Ok(());
    for _ in 0..ticks {
        let t = walker.sim().time_s();
        if let Err(e) = walker.tick(command) {
            result = Err(e);
            break;
        }
        let q = walker.engine().output().joint_angles_rad;
        let mut line = format!("{t:.6}");
        for v in q.iter().flatten() {
            line += &format!(",{v:.6}");
        }
        writeln!(csv, "{line}").map_err(cannot_write)?;
    }
    csv.flush().map_err(cannot_write)?;
    Ok(result)
}

/// The one-line human-readable form of the run's metrics.
fn print_summary(kind: GaitKind, summary: &Summary) {
    outln!(
        "{} for {:.1} s: {:.3} m at {:.3} m/s ({:.2} body lengths/s), heading change {:.2} deg, \
         height {:.4} m (nominal {:.4}), falls {}, duty factor {:?}, {} physics steps in {:.3} s wall, {:.3} s CPU ({:.0}x real time on one core)",
        kind.name(),
        summary.duration_s,
        summary.distance_m,
        summary.mean_speed_m_s,
        summary.mean_speed_body_lengths_s,
        summary.heading_change_deg,
        summary.mean_height_m,
        summary.nominal_height_m,
        summary.falls,
        summary
            .duty_factor_measured
            .map(|d| (d * 100.0).round() / 100.0),
        summary.physics_steps,
        summary.wall_seconds,
        summary.cpu_seconds,
        summary.duration_s / summary.cpu_seconds
    );
}
