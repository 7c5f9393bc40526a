//! The rerun sink's per-tick data: buffered in columns between batches and sent with
//! `send_columns`, one chunk per entity (see the parent module's *Cost*).

use rerun::EntityPath;

use super::{
    FORCE_ARROW_M_PER_N, PLOT_FORCE, PLOT_JOINTS, RerunRecorder, TIMELINE_SIM_TIME, TIMELINE_TICK,
    f32x3,
};
use crate::RecordError;

/// Per-tick data not yet sent; the vectors keep their capacity between batches.
#[derive(Default)]
pub(super) struct Pending {
    pub(super) ticks: Vec<i64>,
    pub(super) times_secs: Vec<f64>,
    /// Indexed like `RerunRecorder::transform_paths`: the poses of the ticks the body
    /// moved at, and those ticks' rows of `ticks`.
    pub(super) translations_m: Vec<Vec<[f32; 3]>>,
    pub(super) rotations_xyzw: Vec<Vec<[f32; 4]>>,
    pub(super) pose_rows: Vec<Vec<usize>>,
    pub(super) tool_m: Vec<[f32; 3]>,
    /// Three per row.
    pub(super) force_world_n: Vec<f64>,
    /// `RerunRecorder::joint_count` per row.
    pub(super) joints_rad: Vec<f64>,
    /// A predicate is monitored only while its task runs, so each has its own times.
    pub(super) margins: Vec<Series>,
}

impl Pending {
    /// Empties every buffer, keeping its capacity.
    pub(super) fn clear(&mut self) {
        self.ticks.clear();
        self.times_secs.clear();
        self.translations_m.iter_mut().for_each(Vec::clear);
        self.rotations_xyzw.iter_mut().for_each(Vec::clear);
        self.pose_rows.iter_mut().for_each(Vec::clear);
        self.tool_m.clear();
        self.force_world_n.clear();
        self.joints_rad.clear();
        for series in &mut self.margins {
            series.ticks.clear();
            series.times_secs.clear();
            series.values.clear();
        }
    }
}

/// The two time columns of a chunk's rows: the `tick` and `sim_time` timelines.
fn time_index(
    ticks: impl IntoIterator<Item = i64>,
    times_secs: impl IntoIterator<Item = f64>,
) -> [rerun::TimeColumn; 2] {
    [
        rerun::TimeColumn::new_sequence(TIMELINE_TICK, ticks),
        rerun::TimeColumn::new_duration_secs(TIMELINE_SIM_TIME, times_secs),
    ]
}

pub(super) struct Series {
    pub(super) path: EntityPath,
    pub(super) ticks: Vec<i64>,
    pub(super) times_secs: Vec<f64>,
    pub(super) values: Vec<f64>,
}

impl RerunRecorder {
    /// Sends the buffered per-tick data, one chunk per entity. The buffers
    /// are emptied even when a send fails, so that a failure loses one batch
    /// instead of misaligning every later one.
    pub(super) fn send_pending(&mut self) -> Result<(), RecordError> {
        let result = self.try_send_pending();
        self.pending.clear();
        result
    }

    fn try_send_pending(&mut self) -> Result<(), RecordError> {
        let rec = self.rec()?.clone();
        let path = self.path.clone();
        let err = |e: &dyn std::fmt::Display| RecordError::Rerun {
            path: path.display().to_string(),
            message: e.to_string(),
        };
        let p = &mut self.pending;
        if !p.ticks.is_empty() {
            let batch_index = time_index(p.ticks.iter().copied(), p.times_secs.iter().copied());
            let index = || batch_index.clone();
            for (((entity, translations), rotations), rows) in self
                .transform_paths
                .iter()
                .zip(&mut p.translations_m)
                .zip(&mut p.rotations_xyzw)
                .zip(&mut p.pose_rows)
            {
                if translations.is_empty() {
                    continue; // a body that did not move, or one removed from the world
                }
                // A body that moved at every buffered tick shares the batch's times.
                let own_index = (rows.len() != p.ticks.len()).then(|| {
                    time_index(
                        rows.iter().map(|&r| p.ticks[r]),
                        rows.iter().map(|&r| p.times_secs[r]),
                    )
                });
                rows.clear();
                let columns = rerun::Transform3D::update_fields()
                    .with_many_translation(translations.drain(..))
                    .with_many_quaternion(rotations.drain(..).map(rerun::Quaternion::from_xyzw))
                    .columns_of_unit_batches()
                    .map_err(|e| err(&e))?;
                rec.send_columns(entity.clone(), own_index.unwrap_or_else(index), columns)
                    .map_err(|e| err(&e))?;
            }
            let arrows = rerun::Arrows3D::update_fields()
                .with_vectors(
                    p.force_world_n
                        .chunks_exact(3)
                        .map(|f| f32x3([f[0], f[1], f[2]]).map(|x| x * FORCE_ARROW_M_PER_N)),
                )
                .with_origins(p.tool_m.drain(..))
                .columns_of_unit_batches()
                .map_err(|e| err(&e))?;
            rec.send_columns("world/wrist_force", index(), arrows)
                .map_err(|e| err(&e))?;
            // One row of three scalars (x, y, z) per tick, and one of a scalar per joint.
            let rows = p.ticks.len();
            let force = rerun::Scalars::new(p.force_world_n.drain(..))
                .columns(std::iter::repeat_n(3, rows))
                .map_err(|e| err(&e))?;
            rec.send_columns(PLOT_FORCE, index(), force)
                .map_err(|e| err(&e))?;
            if self.joint_count > 0 {
                let joints = rerun::Scalars::new(p.joints_rad.drain(..))
                    .columns(std::iter::repeat_n(self.joint_count, rows))
                    .map_err(|e| err(&e))?;
                rec.send_columns(PLOT_JOINTS, index(), joints)
                    .map_err(|e| err(&e))?;
            }
            p.ticks.clear();
            p.times_secs.clear();
        }
        for series in &mut p.margins {
            if series.ticks.is_empty() {
                continue;
            }
            let index = time_index(series.ticks.drain(..), series.times_secs.drain(..));
            let columns = rerun::Scalars::new(series.values.drain(..))
                .columns_of_unit_batches()
                .map_err(|e| err(&e))?;
            rec.send_columns(series.path.clone(), index, columns)
                .map_err(|e| err(&e))?;
        }
        Ok(())
    }
}
