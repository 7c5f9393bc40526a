//! What the wrist force/torque sensor reports, and the sensor's imperfections.

use nalgebra::{Isometry3, Vector3, Vector6};

use crate::spec::SensorSpec;

/// A force/torque reading: what the environment exerts on the tool side of the sensor.
///
/// Pressing the tool down onto a table reads a force of `+z` in the world frame. Torques are
/// about the sensor frame's origin. Gravity and inertia of the tool are not included: the
/// reading is that of an ideally gravity-compensated sensor, so it is zero in free space.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force in the sensor frame, N.
    pub force_sensor_n: Vector3<f64>,
    /// Torque about the sensor origin in the sensor frame, N·m.
    pub torque_sensor_nm: Vector3<f64>,
    /// The same force in world axes, N.
    pub force_world_n: Vector3<f64>,
    /// The same torque (about the sensor origin) in world axes, N·m.
    pub torque_world_nm: Vector3<f64>,
}

impl Wrench {
    /// Builds the reading from a world-frame wrench about the sensor origin.
    pub fn from_world(
        world_from_sensor: &Isometry3<f64>,
        force_world_n: Vector3<f64>,
        torque_world_nm: Vector3<f64>,
    ) -> Wrench {
        let to_sensor = world_from_sensor.rotation.inverse();
        Wrench {
            force_sensor_n: to_sensor * force_world_n,
            torque_sensor_nm: to_sensor * torque_world_nm,
            force_world_n,
            torque_world_nm,
        }
    }

    /// Builds the reading from a sensor-frame wrench.
    pub fn from_sensor(
        world_from_sensor: &Isometry3<f64>,
        force_sensor_n: Vector3<f64>,
        torque_sensor_nm: Vector3<f64>,
    ) -> Wrench {
        Wrench {
            force_sensor_n,
            torque_sensor_nm,
            force_world_n: world_from_sensor.rotation * force_sensor_n,
            torque_world_nm: world_from_sensor.rotation * torque_sensor_nm,
        }
    }
}

/// A named thing touching the tool (the links beyond the F/T sensor).
#[derive(Debug, Clone, PartialEq)]
pub struct ToolContact {
    /// The object's name, or the robot link's name if the tool touches the robot itself.
    pub object: String,
    /// Sum of the normal contact forces, N (always ≥ 0).
    pub normal_force_n: f64,
    /// Force-weighted contact normal, pointing from the object into the tool (world frame).
    pub normal_world: Vector3<f64>,
}

/// A named thing touching one gripper finger.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerContact {
    /// The finger's joint name (e.g. `finger_left_joint`).
    pub finger: String,
    /// The object's name, or a robot link's name.
    pub object: String,
    /// Sum of the normal contact forces, N.
    pub normal_force_n: f64,
}

/// Filter, noise and bias state of the sensor, advanced once per step.
#[derive(Debug, Clone)]
pub(crate) struct SensorModel {
    alpha: f64,
    filtered: Option<Vector6<f64>>,
    noise_std: [f64; 2],
    rng: SplitMix64,
    pub bias: [f64; 6],
}

impl SensorModel {
    pub fn new(spec: &SensorSpec, dt_secs: f64) -> SensorModel {
        // First-order low-pass discretised exactly for a constant step: y += α (x − y).
        let alpha = spec.lowpass_hz.map_or(1.0, |fc| {
            1.0 - (-2.0 * std::f64::consts::PI * fc * dt_secs).exp()
        });
        SensorModel {
            alpha,
            filtered: None,
            noise_std: [spec.noise_std_n, spec.noise_std_nm],
            rng: SplitMix64(spec.seed),
            bias: spec.bias,
        }
    }

    /// Turns the true sensor-frame wrench `[f; τ]` into the reported one.
    pub fn measure(&mut self, truth: Vector6<f64>) -> Vector6<f64> {
        let filtered = match self.filtered {
            Some(prev) => prev + (truth - prev) * self.alpha,
            None => truth,
        };
        self.filtered = Some(filtered);
        let mut out = filtered;
        for i in 0..6 {
            let std = self.noise_std[i / 3];
            // Draw even when std is 0 so that turning noise on for forces only does not
            // shift the torque noise sequence.
            let n = self.rng.gaussian();
            out[i] += std * n + self.bias[i];
        }
        out
    }
}

/// A tiny, fixed PRNG: the noise sequence for a seed never changes with a dependency update.
#[derive(Debug, Clone)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    #[allow(clippy::cast_precision_loss)]
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal by Box–Muller (one of the pair is dropped: simplicity over speed).
    fn gaussian(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowpass_reaches_63_percent_after_one_time_constant() {
        let spec = SensorSpec {
            lowpass_hz: Some(10.0),
            ..SensorSpec::default()
        };
        let mut model = SensorModel::new(&spec, 0.001);
        model.measure(Vector6::zeros());
        let tau_steps = (1.0 / (2.0 * std::f64::consts::PI * 10.0) / 0.001).round() as usize;
        let mut y = Vector6::zeros();
        for _ in 0..tau_steps {
            y = model.measure(Vector6::repeat(1.0));
        }
        assert!((y[0] - 0.632).abs() < 0.02, "{}", y[0]);
    }

    #[test]
    fn noise_is_seeded_and_has_the_requested_spread() {
        let spec = SensorSpec {
            noise_std_n: 0.5,
            seed: 7,
            ..SensorSpec::default()
        };
        let draw = |spec: &SensorSpec| {
            let mut m = SensorModel::new(spec, 0.001);
            (0..4000)
                .map(|_| m.measure(Vector6::zeros())[2])
                .collect::<Vec<_>>()
        };
        let a = draw(&spec);
        assert_eq!(a, draw(&spec));
        let mean = a.iter().sum::<f64>() / a.len() as f64;
        let std = (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
        assert!(
            mean.abs() < 0.05 && (std - 0.5).abs() < 0.03,
            "mean {mean} std {std}"
        );
    }
}
