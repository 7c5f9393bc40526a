//! A digest of everything a run records, tick by tick, for the determinism
//! check: the same scenario must give the same bits.
//!
//! FNV-1a over the bit patterns of every number (so `-0.0` and `0.0`
//! differ, as they would in a recording), the strings, and the order of
//! both. Not cryptographic: it guards against accidents, not adversaries.

use taskgram_record::{self as rec, Recorder};

const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

#[derive(Debug, Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(OFFSET)
    }
    fn bytes(&mut self, b: &[u8]) {
        for x in b {
            self.0 ^= u64::from(*x);
            self.0 = self.0.wrapping_mul(PRIME);
        }
    }
    fn u64(&mut self, x: u64) {
        self.bytes(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        self.u64(x.to_bits());
    }
    fn f64s(&mut self, xs: &[f64]) {
        self.u64(xs.len() as u64);
        for x in xs {
            self.f64(*x);
        }
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.bytes(s.as_bytes());
    }
    fn pose(&mut self, p: &rec::Pose) {
        self.f64s(&p.translation);
        self.f64s(&p.rotation_xyzw);
    }
}

/// Identifies an expansion of a suite: the ordered runs and their parameters.
#[derive(Debug, Clone)]
pub struct Fingerprint(Fnv);

impl Fingerprint {
    pub fn new() -> Fingerprint {
        Fingerprint(Fnv::new())
    }

    pub fn add(&mut self, s: &str) {
        self.0.str(s);
    }

    pub fn finish(&self) -> String {
        format!("fnv1a64:{:016x}", self.0.0)
    }
}

impl Default for Fingerprint {
    fn default() -> Self {
        Fingerprint::new()
    }
}

/// A [`Recorder`] that keeps one digest per recorded tick and one of the
/// events, instead of writing files.
#[derive(Debug, Clone, Default)]
pub struct DigestRecorder {
    /// One per tick sample, in order: where two runs first differ.
    pub tick_digests: Vec<(u64, u64)>,
    events: Vec<u64>,
}

impl DigestRecorder {
    /// Mix in data the recorder did not see (a [`StatsDigest`]).
    pub fn add(&mut self, x: u64) {
        self.events.push(x);
    }

    /// The digest of the whole run, as `fnv1a64:` and 16 hex digits.
    pub fn digest(&self) -> String {
        let mut h = Fnv::new();
        for (tick, d) in &self.tick_digests {
            h.u64(*tick);
            h.u64(*d);
        }
        h.u64(u64::MAX);
        for e in &self.events {
            h.u64(*e);
        }
        format!("fnv1a64:{:016x}", h.0)
    }

    /// The first tick whose recorded data differ between two runs, or
    /// `None` when they are identical tick by tick.
    pub fn first_difference(&self, other: &DigestRecorder) -> Option<u64> {
        let n = self.tick_digests.len().min(other.tick_digests.len());
        for i in 0..n {
            if self.tick_digests[i] != other.tick_digests[i] {
                return Some(self.tick_digests[i].0.min(other.tick_digests[i].0));
            }
        }
        if self.tick_digests.len() != other.tick_digests.len() {
            let longer = if self.tick_digests.len() > n {
                self
            } else {
                other
            };
            return Some(longer.tick_digests[n].0);
        }
        None
    }
}

impl Recorder for DigestRecorder {
    fn begin(&mut self, _: &rec::RunHeader) -> Result<(), rec::RecordError> {
        Ok(())
    }

    fn event(&mut self, e: &rec::EventRecord) -> Result<(), rec::RecordError> {
        let mut h = Fnv::new();
        h.str(&e.label);
        h.str(&format!("{:?}", e.kind));
        h.str(&e.subject);
        h.u64(e.tick);
        h.f64(e.time_secs);
        h.str(&e.detail);
        self.events.push(h.0);
        Ok(())
    }

    fn tick(&mut self, s: &rec::TickSample) -> Result<(), rec::RecordError> {
        let mut h = Fnv::new();
        h.u64(s.tick);
        h.f64(s.time_secs);
        h.u64(s.body_poses.len() as u64);
        for p in &s.body_poses {
            h.u64(u64::from(p.is_some()));
            if let Some(p) = p {
                h.pose(p);
            }
        }
        h.pose(&s.tool_pose);
        h.f64s(&s.force_sensor_n);
        h.f64s(&s.torque_sensor_nm);
        h.f64s(&s.force_world_n);
        h.f64s(&s.torque_world_nm);
        h.f64s(&s.joint_positions_rad);
        h.f64s(&s.joint_velocities_radps);
        h.u64(s.commands.len() as u64);
        for c in &s.commands {
            h.str(&c.task);
            h.f64s(&c.linear_mps);
            h.f64s(&c.angular_radps);
        }
        h.u64(s.predicates.len() as u64);
        for p in &s.predicates {
            h.str(&p.name);
            h.str(p.role.as_str());
            h.u64(u64::from(p.value));
            h.f64(p.margin);
        }
        h.u64(s.active_tasks.len() as u64);
        for t in &s.active_tasks {
            h.str(t);
        }
        self.tick_digests.push((s.tick, h.0));
        Ok(())
    }

    fn finish(&mut self, s: &rec::RunSummary) -> Result<(), rec::RecordError> {
        let mut h = Fnv::new();
        h.str(&s.outcome);
        h.u64(u64::from(s.member));
        h.u64(s.ticks);
        h.f64(s.sim_secs);
        self.events.push(h.0);
        Ok(())
    }
}

/// Digest of the run's own per-tick statistics (`RunReport::stats`), which
/// the recorder does not see: contact forces by object. Folded tick by tick
/// ([`taskgram_exec::Run::drain_samples`]), so that a long run does not keep them.
#[derive(Debug, Clone, Copy)]
pub struct StatsDigest(Fnv);

impl StatsDigest {
    pub fn new() -> StatsDigest {
        StatsDigest(Fnv::new())
    }

    pub fn add(&mut self, s: &taskgram_exec::run::StatSample) {
        let h = &mut self.0;
        h.f64(s.time_secs);
        h.u64(s.tasks.len() as u64);
        for t in &s.tasks {
            h.str(t);
        }
        h.f64s(&s.force_world_n);
        h.f64s(&s.tool_position);
        h.u64(s.contacts.len() as u64);
        for (name, f) in &s.contacts {
            h.str(name);
            h.f64(*f);
        }
    }

    pub fn finish(&self) -> u64 {
        self.0.0
    }
}

impl Default for StatsDigest {
    fn default() -> Self {
        StatsDigest::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(tick: u64, fz: f64) -> rec::TickSample {
        rec::TickSample {
            tick,
            time_secs: tick as f64 * 0.001,
            body_poses: vec![],
            tool_pose: rec::Pose {
                translation: [0.0; 3],
                rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
            },
            force_sensor_n: [0.0, 0.0, fz],
            torque_sensor_nm: [0.0; 3],
            force_world_n: [0.0; 3],
            torque_world_nm: [0.0; 3],
            joint_positions_rad: vec![0.0; 6],
            joint_velocities_radps: vec![0.0; 6],
            commands: vec![],
            predicates: vec![],
            active_tasks: vec!["P".into()],
        }
    }

    fn recorded(fz: &[f64]) -> DigestRecorder {
        let mut r = DigestRecorder::default();
        for (i, f) in fz.iter().enumerate() {
            r.tick(&sample(i as u64, *f)).unwrap();
        }
        r
    }

    #[test]
    fn identical_runs_have_identical_digests() {
        let (a, b) = (recorded(&[1.0, 2.0, 3.0]), recorded(&[1.0, 2.0, 3.0]));
        assert_eq!(a.digest(), b.digest());
        assert_eq!(a.first_difference(&b), None);
    }

    #[test]
    fn one_bit_in_one_tick_is_found_at_that_tick() {
        let a = recorded(&[1.0, 2.0, 3.0]);
        let b = recorded(&[1.0, f64::from_bits(2.0f64.to_bits() + 1), 3.0]);
        assert_ne!(a.digest(), b.digest());
        assert_eq!(a.first_difference(&b), Some(1));
        // The sign of zero is data too.
        assert_eq!(
            recorded(&[0.0]).first_difference(&recorded(&[-0.0])),
            Some(0)
        );
    }

    #[test]
    fn a_shorter_run_differs_where_it_stops() {
        let a = recorded(&[1.0, 2.0, 3.0]);
        let b = recorded(&[1.0, 2.0]);
        assert_eq!(a.first_difference(&b), Some(2));
        assert_eq!(b.first_difference(&a), Some(2));
    }
}
