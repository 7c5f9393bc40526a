//! The contact forces a program's monitors read ([`crate::vocab::Plans::channels`]),
//! measured once per tick and low-passed as a wrist sensor is: the solver's per-object normal
//! forces (oracle mode), or the wrist's force along an object's nominal surface normal
//! (sensed mode). Each channel's filter runs from the run's first tick, whichever servos
//! read it, so two predicates on the same contact see the same value.

use crate::eval::{Sensed, tool_point};
use crate::vocab::{Body, Channel, Measure, Reading};
use taskgram_sim::{BodyKind, Sim};

/// Every channel's filter state.
#[derive(Debug, Clone)]
pub struct ChannelBank {
    channels: Vec<Channel>,
    /// Per channel: the first-order low-pass's `α` for the step (1: no filter).
    alpha: Vec<f64>,
    filtered: Vec<Option<f64>>,
}

impl ChannelBank {
    pub fn new(channels: &[Channel], dt_secs: f64) -> ChannelBank {
        ChannelBank {
            alpha: channels
                .iter()
                .map(|c| lowpass_alpha(c.filter_hz, dt_secs))
                .collect(),
            filtered: vec![None; channels.len()],
            channels: channels.to_vec(),
        }
    }

    /// Measures every channel after a step and writes this tick's readings into `sensed`.
    pub fn update(&mut self, sim: &Sim, sensed: &mut Sensed) {
        let mut readings = std::mem::take(&mut sensed.channels);
        readings.clear();
        for (i, ch) in self.channels.iter().enumerate() {
            let (raw_n, touching) = measure(&ch.measure, sim, sensed);
            let filtered_n = match self.filtered[i] {
                // The filter starts at the first value, as the wrist sensor's does.
                None => raw_n,
                Some(prev) => prev + self.alpha[i] * (raw_n - prev),
            };
            self.filtered[i] = Some(filtered_n);
            readings.push(Reading {
                raw_n,
                filtered_n,
                touching,
            });
        }
        sensed.channels = readings;
    }
}

/// A first-order low-pass discretised exactly for a constant step, `y += α (x − y)`: the
/// wrist sensor's filter (`taskgram_sim`'s `SensorSpec::lowpass_hz`).
pub fn lowpass_alpha(cutoff_hz: Option<f64>, dt_secs: f64) -> f64 {
    cutoff_hz.map_or(1.0, |fc| {
        1.0 - (-2.0 * std::f64::consts::PI * fc * dt_secs).exp()
    })
}

/// (force, touching) this tick.
fn measure(m: &Measure, sim: &Sim, sensed: &Sensed) -> (f64, bool) {
    match m {
        Measure::Contact {
            subject: Body::Tool,
            object: Some(o),
        } => sensed.contact_force(o).map_or((0.0, false), |f| (f, true)),
        Measure::Contact {
            subject: Body::Tool,
            object: None,
        } => {
            let f: f64 = sensed.contacts.iter().map(|c| c.normal_force_n).sum();
            (f, !sensed.contacts.is_empty())
        }
        Measure::Contact {
            subject: Body::Object(s),
            object,
        } => {
            // An object removed by a fault touches nothing.
            let contacts = sim.object_contacts(s).unwrap_or_default();
            let touching: Vec<f64> = contacts
                .iter()
                .filter(|c| match object {
                    Some(o) => c.other == *o,
                    // "Anything": the environment, not the hand holding it.
                    None => c.other_kind == BodyKind::Object,
                })
                .map(|c| c.normal_force_n)
                .collect();
            (touching.iter().sum(), !touching.is_empty())
        }
        Measure::Wrist { object } => {
            let f = match object {
                Some(spec) => {
                    let surface = spec.nearest_surface(&tool_point(sensed));
                    sensed.force_world_n.dot(&surface.normal_world)
                }
                None => sensed.force_world_n.norm(),
            };
            (f, f > 0.0)
        }
    }
}
