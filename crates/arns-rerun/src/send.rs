//! Sending the recorder's buffers: each entity on its turn of the [`Staggered`] schedules
//! (`RerunRecorder::rows` for the per-step entities, `RerunRecorder::pose_rows` for the body
//! poses), and everything left at the end.

use std::sync::Arc;

use ::rerun::external::arrow::array::Float64Array;
use ::rerun::SerializedComponentBatch;

use super::*;

/// Members of `RerunRecorder::rows` after the groups that keep their own rows: the contact
/// (point and force arrow), each of the `lanes` lanes (mechanical, thermal, one per skin
/// patch, each with its pads' colours), the events, and with a skin its contacts (points and
/// arrows). Without a skin: 4, as before there were skins, so those recordings keep their
/// schedule.
pub(crate) const fn extra_members(lanes: usize, skin: bool) -> usize {
    1 + lanes + 1 + skin as usize
}
/// A body's poses are sent every `POSE_BATCHES` batches of the per-step entities: at 60 Hz
/// a pose row is 1/17 of a 1 kHz step's scalars, so longer pose batches cost little buffer
/// memory and save chunks (one per body per send).
pub(crate) const POSE_BATCHES: usize = 4;

impl RerunRecorder {
    /// After a step: sends every member whose turn it is, and a buffer that is full.
    pub(super) fn send_due(&mut self, pose_pushed: bool) -> Result<(), RecordError> {
        let g = self.groups.len();
        for i in 0..g {
            if self.rows.due(i) {
                self.send_group(i)?;
            }
        }
        let c = &self.contact;
        if self.rows.due(g) || c.times.len() == c.times.capacity() {
            self.send_contact()?;
        }
        let nl = self.lanes.len();
        for l in 0..nl {
            let lane = &self.lanes[l];
            if self.rows.due(g + 1 + l) || lane.times.len() == lane.times.capacity() {
                self.send_lane(l)?;
            }
        }
        if self.rows.due(g + 1 + nl) {
            self.cut_events()?;
        }
        if let Some(skin) = &self.skin {
            if self.rows.due(g + 2 + nl) || skin.contacts.full() {
                self.send_skin()?;
            }
        }
        if pose_pushed {
            for b in 0..self.body_paths.len() {
                if self.pose_rows.due(b) {
                    self.send_pose(b)?;
                }
            }
        }
        Ok(())
    }

    /// Sends everything not sent yet (at the end of a recording), one entity at a time: each
    /// send waits until the stream has written the one before, so the memory in flight is one
    /// entity's batch, as during the run, not every buffer's at once.
    pub(super) fn send_all(&mut self) -> Result<(), RecordError> {
        for i in 0..self.groups.len() {
            if self.rows.pending(i) > 0 {
                self.send_group(i)?;
                self.written()?;
            }
        }
        for b in 0..self.body_paths.len() {
            if self.pose_rows.pending(b) > 0 {
                self.send_pose(b)?;
                self.written()?;
            }
        }
        self.send_contact()?;
        for l in 0..self.lanes.len() {
            self.send_lane(l)?;
        }
        self.send_skin()?;
        self.cut_events()
    }

    /// Waits until the stream has handed everything sent so far to its sinks.
    fn written(&self) -> Result<(), RecordError> {
        let stream = self.stream.as_ref().ok_or(RecordError::Finished)?;
        stream.flush_blocking().map_err(|e| RecordError::Sink {
            message: e.to_string(),
        })
    }

    fn send_group(&mut self, i: usize) -> Result<(), RecordError> {
        let stream = self.stream.as_ref().ok_or(RecordError::Finished)?;
        let rows = self.rows.pending(i);
        let g = &mut self.groups[i];
        if rows > 0 {
            let times = self.rows.index(i);
            // The buffer becomes the Arrow values array as it is (no copy), and a new one of
            // the same capacity takes its place. `Scalars::new(iter)` would collect the values
            // through per-element component wrappers, a transient of about 8× the batch
            // (7.1 MB for a 7-joint group of 16 000 steps, measured with massif), which was
            // the largest allocation of a recording.
            let capacity = g.values.capacity();
            let values = std::mem::replace(&mut g.values, Vec::with_capacity(capacity));
            let column = SerializedComponentBatch::new(
                Arc::new(Float64Array::from(values)),
                Scalars::descriptor_scalars(),
            )
            .partitioned(std::iter::repeat_n(g.fields.len(), rows))?;
            stream.send_columns(g.path.clone(), index_columns(times), [column])?;
            self.sends += 1;
        }
        g.values.clear();
        self.rows.sent(i);
        Ok(())
    }

    fn send_pose(&mut self, b: usize) -> Result<(), RecordError> {
        let stream = self.stream.as_ref().ok_or(RecordError::Finished)?;
        let tr = &mut self.poses.translations[b];
        let qs = &mut self.poses.quaternions[b];
        if !tr.is_empty() {
            let times = self.pose_rows.index(b);
            stream.send_columns(
                self.body_paths[b].clone(),
                index_columns(times),
                Transform3D::update_fields()
                    .with_many_translation(tr.iter().copied())
                    .with_many_quaternion(qs.iter().copied())
                    .columns_of_unit_batches()?,
            )?;
            self.sends += 1;
        }
        tr.clear();
        qs.clear();
        self.pose_rows.sent(b);
        Ok(())
    }

    fn send_contact(&mut self) -> Result<(), RecordError> {
        let stream = self.stream.as_ref().ok_or(RecordError::Finished)?;
        let c = &mut self.contact;
        if c.times.is_empty() {
            return Ok(());
        }
        let index = || index_columns(c.times.iter().copied());
        stream.send_columns(
            self.paths.contact_point.clone(),
            index(),
            Points3D::update_fields()
                .with_positions(c.points.iter().copied())
                .columns(c.lengths.iter().copied())?,
        )?;
        stream.send_columns(
            self.paths.contact_force.clone(),
            index(),
            Arrows3D::update_fields()
                .with_vectors(c.vectors.iter().copied())
                .with_origins(c.points.iter().copied())
                .columns(c.lengths.iter().copied())?,
        )?;
        self.sends += 2;
        c.times.clear();
        c.lengths.clear();
        c.points.clear();
        c.vectors.clear();
        Ok(())
    }

    fn send_lane(&mut self, l: usize) -> Result<(), RecordError> {
        let stream = self.stream.as_ref().ok_or(RecordError::Finished)?;
        let lane = &mut self.lanes[l];
        if lane.times.is_empty() {
            return Ok(());
        }
        stream.send_columns(
            lane.path.clone(),
            index_columns(lane.times.iter().copied()),
            StateChange::new()
                .with_state(lane.states.iter().copied())
                .columns_of_unit_batches()?,
        )?;
        self.sends += 1 + skin::send_pad_colors(stream, lane)?;
        lane.times.clear();
        lane.states.clear();
        Ok(())
    }

    fn send_skin(&mut self) -> Result<(), RecordError> {
        let stream = self.stream.as_ref().ok_or(RecordError::Finished)?;
        if let Some(skin) = &mut self.skin {
            self.sends += skin.send(stream)?;
        }
        Ok(())
    }

    /// Cuts the events logged so far into a chunk (the batcher never flushes by itself).
    fn cut_events(&mut self) -> Result<(), RecordError> {
        if !self.events_pending {
            return Ok(());
        }
        self.events_pending = false;
        let stream = self.stream.as_ref().ok_or(RecordError::Finished)?;
        self.sends += 1;
        stream.flush_async().map_err(|e| RecordError::Sink {
            message: e.to_string(),
        })
    }

    /// Batches handed to the stream so far (`send_columns` calls, one chunk each, and cuts of
    /// the logged events into a chunk; the static part is not counted).
    pub fn sends(&self) -> u64 {
        self.sends
    }
}

/// The index column of a send: `sim_time`, the recording's one timeline (see the crate docs
/// for why there is no `step` timeline).
pub(crate) fn index_columns(times: impl Iterator<Item = f64>) -> [TimeColumn; 1] {
    [TimeColumn::new_duration_secs(TIMELINE_SIM_TIME, times)]
}
