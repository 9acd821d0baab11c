//! The three rapier topologies of the same robot (`sim_rapier::Topology`) side by side:
//! cost per physics step, accuracy against a dt 1/1000 run, stability at each dt.
//!
//! ```sh
//! cargo run --release --example topologies -- --repeats 2       # docs/performance/topologies.md
//! cargo run --release --example topologies -- --seconds 4 --gaits tripod --json
//! cargo run --release --example topologies -- --topologies single,impulse@8 --armature-kg-m2 0
//! ```
//!
//! Every run walks a fixed gait forward at 0.15 m/s through the same `Walker`, retimed
//! with `SimConfig::retimed` as `walk --dt` does (the servo damping keeps its effective
//! value at every substep). The control period stays near 1/120 s: the nearest whole
//! number of physics steps, at least one (1/1000: 8 steps, 125 Hz; 1/60: one step, 60 Hz).
//! A topology is `single`, `legs` or `impulse`, optionally `@N` for N solver iterations
//! (substeps) instead of the default's 2. Impulse joints get no armature (rapier has
//! none for them); the others the default's unless `--armature-kg-m2` says otherwise.
//! The runs are interleaved (each gait and dt runs every topology in turn, `--repeats`
//! times) so background load falls on all alike; the CPU time per step is the least over
//! the repeats (the physics is deterministic: the repeats only retime it).

#[macro_use]
#[path = "common/stdout.rs"]
mod stdout;

use clap::Parser;
use cpu_time::ProcessTime;
use gait_core::{BodyCommand, GaitKind, GaitMode};
use serde::Serialize;
use sim_rapier::{RobotDescription, Topology, Walker, WalkerConfig};

/// Command-line arguments.
#[derive(Debug, Parser)]
#[command(about = "Compare the rapier topologies of the hexapod: cost, accuracy, stability")]
struct Args {
    /// Simulated seconds per run.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// Gaits, comma-separated: tripod, tetrapod, wave.
    #[arg(long, default_value = "tripod,wave,tetrapod", value_delimiter = ',')]
    gaits: Vec<String>,
    /// Physics rates, steps per second, comma-separated; the first is the reference
    /// the others are compared with.
    #[arg(long, default_value = "1000,480,240,120,60", value_delimiter = ',')]
    rates_hz: Vec<u32>,
    /// Topologies, comma-separated (`single`, `legs`, `impulse`, each optionally `@N`
    /// solver iterations); the first is the one every run is also compared with.
    #[arg(
        long,
        default_value = "single,legs,legs@8,impulse,impulse@8,impulse@16",
        value_delimiter = ','
    )]
    topologies: Vec<String>,
    /// Armature of the servo joints that can take one, kg·m² (default: the
    /// configuration's; impulse joints always get none).
    #[arg(long)]
    armature_kg_m2: Option<f32>,
    /// Timed repeats of every run (the least CPU time counts).
    #[arg(long, default_value_t = 1)]
    repeats: u32,
    /// Print the rows as JSON instead of a markdown table.
    #[arg(long)]
    json: bool,
}

/// Errors of the example.
type BoxError = Box<dyn std::error::Error>;

/// One topology as the study runs it.
#[derive(Debug, Clone, Copy)]
struct Variant {
    topology: Topology,
    /// Solver iterations per physics step (`None`: the configuration's).
    solver_iterations: Option<usize>,
}

impl Variant {
    fn parse(s: &str) -> Result<Self, BoxError> {
        let (name, iterations) = match s.split_once('@') {
            Some((n, i)) => (
                n,
                Some(i.parse::<usize>().map_err(|e| format!("`{s}`: {e}"))?),
            ),
            None => (s, None),
        };
        let topology = Topology::from_name(name)
            .ok_or_else(|| format!("unknown topology `{name}`: single, legs or impulse"))?;
        Ok(Self {
            topology,
            solver_iterations: iterations,
        })
    }

    fn label(&self) -> String {
        match self.solver_iterations {
            Some(n) => format!("{}@{n}", self.topology.name()),
            None => self.topology.name().to_string(),
        }
    }
}

/// What one run measured.
#[derive(Debug, Clone, Serialize)]
struct Row {
    topology: String,
    gait: String,
    rate_hz: u32,
    solver_iterations: usize,
    physics_steps_per_control: u32,
    /// `ok`, `fell` or `unstable: <error>`.
    status: String,
    /// Least process CPU time per physics step over the repeats, microseconds.
    cpu_us_per_step: f64,
    physics_steps: u64,
    mean_speed_m_s: f64,
    /// Measured duty factor, mean over the six legs.
    duty_factor: f64,
    mean_height_m: f64,
    height_std_m: f64,
    /// Largest impulse-joint gap over the run (0 for multibody joints).
    max_gap_anchor_m: f64,
    max_gap_axis_rad: f64,
    /// Differences from the same topology at the reference rate, and from the first
    /// topology at the reference rate (same gait): speed relative, duty and height absolute.
    vs_own_reference: Option<Deviation>,
    vs_first_reference: Option<Deviation>,
}

/// This run minus a reference run.
#[derive(Debug, Clone, Copy, Serialize)]
struct Deviation {
    speed_rel: f64,
    duty_factor: f64,
    height_m: f64,
}

/// Runs the example; an error is printed as its message with exit status 1.
fn main() -> std::process::ExitCode {
    stdout::exit_code(run())
}

fn run() -> Result<(), BoxError> {
    let args = Args::parse();
    let gaits: Vec<GaitKind> = args
        .gaits
        .iter()
        .map(|g| GaitKind::from_name(g).ok_or_else(|| format!("unknown gait `{g}`")))
        .collect::<Result<_, _>>()?;
    let variants: Vec<Variant> = args
        .topologies
        .iter()
        .map(|s| Variant::parse(s))
        .collect::<Result<_, _>>()?;
    if args.rates_hz.is_empty() || args.rates_hz.contains(&0) || variants.is_empty() {
        return Err("need at least one rate (> 0) and one topology".into());
    }
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        return Err(format!("--seconds {} must be finite and > 0", args.seconds).into());
    }
    if args.repeats == 0 {
        return Err("--repeats must be at least 1".into());
    }
    let desc = RobotDescription::hexapod()?;
    let mut rows = Vec::new();
    for &kind in &gaits {
        for &rate in &args.rates_hz {
            let first = rows.len();
            for repeat in 0..args.repeats {
                for (k, v) in variants.iter().enumerate() {
                    let row = run_one(&desc, &args, kind, rate, v)?;
                    if repeat == 0 {
                        rows.push(row);
                    } else {
                        let kept: &mut Row = &mut rows[first + k];
                        kept.cpu_us_per_step = kept.cpu_us_per_step.min(row.cpu_us_per_step);
                    }
                }
            }
        }
    }
    add_deviations(&mut rows, &args, &variants);
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print_table(&rows, &args);
    }
    Ok(())
}

/// The walker of one run: `kind` in variant `v` at `rate` steps per second.
fn walker(
    desc: &RobotDescription,
    args: &Args,
    kind: GaitKind,
    rate: u32,
    v: &Variant,
) -> Result<Walker, sim_rapier::SimError> {
    let mut config = WalkerConfig::default();
    config.engine.mode = GaitMode::Fixed(kind.gait());
    config.sim.topology = v.topology;
    if v.topology == Topology::ImpulseJoints {
        config.sim.servo.armature_kg_m2 = 0.0;
    } else if let Some(a) = args.armature_kg_m2 {
        config.sim.servo.armature_kg_m2 = a;
    }
    let dt = 1.0 / rate as f32;
    config.sim = config.sim.retimed(Some(dt), v.solver_iterations)?;
    config.physics_steps_per_control = ((1.0 / 120.0) / dt).round().max(1.0) as u32;
    let reach_m = args.seconds as f32 * config.engine.limits.max_speed_m_s + 10.0;
    config.sim.ground_half_extent_m = reach_m
        .max(config.sim.ground_half_extent_m)
        .min(sim_rapier::MAX_GROUND_HALF_EXTENT_M);
    Walker::new(desc.clone(), config)
}

/// One run; a simulation error (at build or while walking) is a row, not a failure.
fn run_one(
    desc: &RobotDescription,
    args: &Args,
    kind: GaitKind,
    rate: u32,
    v: &Variant,
) -> Result<Row, BoxError> {
    let mut row = Row {
        topology: v.label(),
        gait: kind.name().to_string(),
        rate_hz: rate,
        solver_iterations: 0,
        physics_steps_per_control: 0,
        status: String::new(),
        cpu_us_per_step: f64::NAN,
        physics_steps: 0,
        mean_speed_m_s: f64::NAN,
        duty_factor: f64::NAN,
        mean_height_m: f64::NAN,
        height_std_m: f64::NAN,
        max_gap_anchor_m: f64::NAN,
        max_gap_axis_rad: f64::NAN,
        vs_own_reference: None,
        vs_first_reference: None,
    };
    let mut w = match walker(desc, args, kind, rate, v) {
        Ok(w) => w,
        Err(e) => {
            row.status = format!("refused: {e}");
            return Ok(row);
        }
    };
    row.solver_iterations = w.config().sim.solver_iterations;
    row.physics_steps_per_control = w.config().physics_steps_per_control;
    let command = BodyCommand::new(0.15, 0.0, 0.0)?;
    let cpu = ProcessTime::now();
    let result = w.run(command, args.seconds);
    let cpu_s = cpu.elapsed().as_secs_f64();
    let s = w.summary();
    row.physics_steps = w.sim().steps();
    row.cpu_us_per_step = cpu_s * 1e6 / row.physics_steps.max(1) as f64;
    let gap = w.sim().max_joint_gap();
    row.max_gap_anchor_m = gap.anchor_m as f64;
    row.max_gap_axis_rad = gap.axis_rad as f64;
    row.status = match result {
        Err(e) => format!("unstable: {e}"),
        Ok(()) if s.falls > 0 => format!("fell ({} falls)", s.falls),
        Ok(()) => "ok".to_string(),
    };
    if row.status == "ok" {
        row.mean_speed_m_s = s.mean_speed_m_s;
        row.duty_factor = s.duty_factor_measured.iter().sum::<f64>() / 6.0;
        row.mean_height_m = s.mean_height_m;
        row.height_std_m = s.height_std_m;
    }
    Ok(row)
}

/// Fills each row's deviations from its topology's and the first topology's run at the
/// first rate (same gait), where both ran without falling.
fn add_deviations(rows: &mut [Row], args: &Args, variants: &[Variant]) {
    let reference_rate = args.rates_hz[0];
    let first = variants[0].label();
    let find = |rows: &[Row], gait: &str, topology: &str| {
        rows.iter()
            .find(|r| r.gait == gait && r.topology == topology && r.rate_hz == reference_rate)
            .filter(|r| r.status == "ok")
            .cloned()
    };
    let snapshot = rows.to_vec();
    for row in rows.iter_mut().filter(|r| r.status == "ok") {
        let deviation = |r: &Row| Deviation {
            speed_rel: row.mean_speed_m_s / r.mean_speed_m_s - 1.0,
            duty_factor: row.duty_factor - r.duty_factor,
            height_m: row.mean_height_m - r.mean_height_m,
        };
        let own = find(&snapshot, &row.gait, &row.topology).map(|r| deviation(&r));
        let first = find(&snapshot, &row.gait, &first).map(|r| deviation(&r));
        row.vs_own_reference = own;
        row.vs_first_reference = first;
    }
}

/// A deviation as `speed % / duty / height mm`.
fn fmt_deviation(d: Option<Deviation>) -> String {
    match d {
        Some(d) => format!(
            "{:+.1} % / {:+.3} / {:+.1}",
            d.speed_rel * 100.0,
            d.duty_factor,
            d.height_m * 1e3
        ),
        None => "-".to_string(),
    }
}

/// The rows as one markdown table.
fn print_table(rows: &[Row], args: &Args) {
    outln!(
        "{} s per run, 0.15 m/s forward. CPU ms per s: CPU time per simulated second. \
         Deviations are speed (relative) / duty factor / height (mm) from the same topology \
         at {} Hz and from `{}` at {} Hz.",
        args.seconds,
        args.rates_hz[0],
        args.topologies[0],
        args.rates_hz[0]
    );
    outln!();
    outln!(
        "| gait | topology | dt | iters | status | µs/step | CPU ms per s | speed m/s | duty | \
         height mm (sd) | max gap mm / mrad | vs own {} Hz | vs {} {} Hz |",
        args.rates_hz[0],
        args.topologies[0],
        args.rates_hz[0]
    );
    outln!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let ok = r.status == "ok";
        let num = |v: f64, digits: usize| {
            if v.is_finite() {
                format!("{v:.digits$}")
            } else {
                "-".to_string()
            }
        };
        let gap = if r.max_gap_anchor_m.is_finite() && !r.topology.starts_with("single") {
            format!(
                "{:.3} / {:.2}",
                r.max_gap_anchor_m * 1e3,
                r.max_gap_axis_rad * 1e3
            )
        } else {
            "-".to_string()
        };
        outln!(
            "| {} | {} | 1/{} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.gait,
            r.topology,
            r.rate_hz,
            r.solver_iterations,
            r.status,
            num(r.cpu_us_per_step, 0),
            num(r.cpu_us_per_step * r.rate_hz as f64 / 1e3, 1),
            num(r.mean_speed_m_s, 3),
            num(r.duty_factor, 3),
            if ok {
                format!("{:.1} ({:.2})", r.mean_height_m * 1e3, r.height_std_m * 1e3)
            } else {
                "-".to_string()
            },
            gap,
            fmt_deviation(r.vs_own_reference),
            fmt_deviation(r.vs_first_reference),
        );
    }
}
