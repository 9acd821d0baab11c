//! What a real robot's sensors would report, accumulated over the physics
//! steps of a control period: the mean normal force on each foot (a load
//! cell reads an average, not one solver step's impulse) and the mechanical
//! energy the servos put in (for the cost of transport).

use crate::RobotDescription;
use crate::ServoParams;

/// Accumulators over the physics steps of one control period.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Sensors {
    /// Sum of each foot's normal force over the period's steps (N).
    force_sum_n: [f64; 6],
    /// Each servo's signed work over the period, `Σ τ_k (q_k - q_{k-1})` (J).
    work_j: [[f64; 3]; 6],
    /// Steps summed.
    steps: u32,
    /// Joint coordinates after the last step (rad, rapier's sign).
    q_last: Option<[[f32; 3]; 6]>,
    /// Mechanical work of all 18 servos up to the last period's end (J).
    energy_j: f64,
}

impl Sensors {
    /// Adds one step's foot forces, and each servo's torque times its
    /// joint's travel over the step.
    pub(crate) fn add_step(
        &mut self,
        forces_n: [f32; 6],
        torques_nm: [[f32; 3]; 6],
        q: [[f32; 3]; 6],
    ) {
        for (s, f) in self.force_sum_n.iter_mut().zip(forces_n) {
            *s += f64::from(f);
        }
        if let Some(q0) = self.q_last {
            for leg in 0..6 {
                for j in 0..3 {
                    let dq = f64::from(q[leg][j] - q0[leg][j]);
                    self.work_j[leg][j] += f64::from(torques_nm[leg][j]) * dq;
                }
            }
        }
        self.q_last = Some(q);
        self.steps += 1;
    }

    /// Ends the period: adds each servo's net work over it, taken positive
    /// (`Σ_joints |Σ_steps τ Δq|`: no regeneration, and the solver's
    /// step-to-step jitter, which a per-step `|τ q̇|` would count as work,
    /// cancels within the period; a joint that reverses inside one period
    /// is undercounted, so the figure depends on the control period), and
    /// returns the mean foot forces (N; `last_n` if no step was taken).
    pub(crate) fn end_period(&mut self, last_n: [f32; 6]) -> [f32; 6] {
        let n = f64::from(self.steps);
        let out = if self.steps == 0 {
            last_n
        } else {
            self.force_sum_n.map(|s| (s / n) as f32)
        };
        self.energy_j += self.work_j.iter().flatten().map(|w| w.abs()).sum::<f64>();
        *self = Self {
            q_last: self.q_last,
            energy_j: self.energy_j,
            ..Self::default()
        };
        out
    }

    /// Mechanical work so far (J).
    pub(crate) fn energy_j(&self) -> f64 {
        self.energy_j
    }
}

/// Each servo's torque estimated from its PD law at the state after a step
/// (rapier's motor is implicit, so this approximates the torque it applied,
/// up to the cap; rapier does not report the motor impulses of multibody
/// joints), from the joint coordinates `q` and velocities `qd`, in rapier's
/// joint sign.
pub(crate) fn servo_torques(
    q: &[[f32; 3]; 6],
    qd: &[[f32; 3]; 6],
    desc: &RobotDescription,
    setpoints_rad: &[[f32; 3]; 6],
    servo: &ServoParams,
) -> [[f32; 3]; 6] {
    let mut tau = [[0.0f32; 3]; 6];
    for leg in 0..6 {
        for role in 0..3 {
            let g = &desc.legs[leg];
            let sp = setpoints_rad[leg][role] * g.axis_sign[role];
            let cap = g.effort_nm[role] * servo.effort_scale;
            tau[leg][role] = (servo.stiffness_nm_per_rad * (sp - q[leg][role])
                - servo.damping_nms_per_rad * qd[leg][role])
                .clamp(-cap, cap);
        }
    }
    tau
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_forces_and_work_of_hand_made_steps() {
        let mut s = Sensors::default();
        let q0 = [[0.0; 3]; 6];
        let mut q1 = q0;
        q1[2][1] = 0.1;
        let mut q2 = q1;
        q2[2][1] = 0.2;
        // Torque 1 then 3 N·m over two steps of 0.1 rad each: 0.4 J; a
        // jitter of +0.05 and -0.05 rad under a constant 2 N·m: 0.
        let mut tau1 = [[0.0; 3]; 6];
        tau1[2][1] = 1.0;
        tau1[0][0] = 2.0;
        let mut tau2 = tau1;
        tau2[2][1] = 3.0;
        let mut j1 = q1;
        j1[0][0] = 0.05;
        let mut j2 = q2;
        j2[0][0] = 0.0;
        s.add_step([0.0; 6], [[0.0; 3]; 6], q0);
        s.add_step([10.0; 6], tau1, j1);
        s.add_step([5.0; 6], tau2, j2);
        let mean = s.end_period([99.0; 6]);
        assert_eq!(mean, [5.0; 6]);
        // 1 * 0.1 + 3 * 0.1 = 0.4; the jitter 2 * 0.05 - 2 * 0.05 = 0.
        assert!((s.energy_j() - 0.4).abs() < 1e-6, "{}", s.energy_j());
        // A new period: no steps, the last forces; no more work.
        assert_eq!(s.end_period([7.0; 6]), [7.0; 6]);
        assert!((s.energy_j() - 0.4).abs() < 1e-6);
    }
}
