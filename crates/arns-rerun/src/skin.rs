//! The whole-arm skin in a recording (a scene with [`SceneGeometry::patches`]): the felt
//! contacts as points and force arrows, a pain lane per patch, and the patches' geoms in the
//! colour of their class. A scene without patches has none of this, so the fingertip
//! scenarios' recordings are what they were before the skin.

use ::rerun::ComponentBatch as _;

use super::groups::{class_color, LaneBuffer, SkinBuffer};
use super::send::index_columns;
use super::statics::log_lane;
use super::*;

/// The skin's part of a recorder.
#[derive(Debug)]
pub(crate) struct Skin {
    /// Patch names, in patch-id order (the contacts' labels).
    pub(crate) names: Vec<String>,
    pub(crate) contacts: SkinBuffer,
    pub(crate) points_path: EntityPath,
    pub(crate) forces_path: EntityPath,
    /// Whether the pads' own colours were sent (once, for a run without patch classes).
    pub(crate) own_colors_sent: bool,
}

/// Radius of a skin contact's point, m: the skin's 3D view frames the whole arm (about
/// 1.2 m), where the fingertip's 4 mm point would be under a pixel.
const POINT_RADIUS_M: f32 = 0.010;
/// Radius of a skin contact's force arrow, m (as the point, for the whole-arm view).
const ARROW_RADIUS_M: f32 = 0.005;

impl Skin {
    /// The skin of `scene` under `root` (`None` without patches) and one lane per patch,
    /// whose pads take its class colour; logs their static part (lane states, styles). Its
    /// contact buffer holds `rows` rows.
    pub(crate) fn attach(
        stream: &RecordingStream,
        root: &EntityPath,
        scene: &SceneGeometry,
        rows: usize,
    ) -> Result<Option<(Self, Vec<LaneBuffer>)>, RecordError> {
        if scene.patches.is_empty() {
            return Ok(None);
        }
        let at = |p: &str| root.join(&EntityPath::from(p));
        let lanes: Vec<LaneBuffer> = scene
            .patches
            .iter()
            .zip(scene.pad_geoms(root))
            .map(|(p, pads)| LaneBuffer::with_pads(root.join(&patch_lane_entity(&p.name)), pads))
            .collect();
        for lane in &lanes {
            log_lane::<PainClass>(stream, lane.path.clone(), &PAIN_CLASS_COLORS)?;
        }
        let skin = Self {
            names: scene.patches.iter().map(|p| p.name.clone()).collect(),
            contacts: SkinBuffer::new(
                rows,
                scene
                    .patches
                    .iter()
                    .map(|p| p.max_contacts)
                    .sum::<usize>()
                    .max(1),
            ),
            points_path: at(ENTITY_SKIN_CONTACTS),
            forces_path: at(ENTITY_SKIN_FORCES),
            own_colors_sent: false,
        };
        stream.log_static(
            skin.points_path.clone(),
            &Points3D::update_fields().with_radii([POINT_RADIUS_M]),
        )?;
        stream.log_static(
            skin.forces_path.clone(),
            &Arrows3D::update_fields().with_radii([ARROW_RADIUS_M]),
        )?;
        Ok(Some((skin, lanes)))
    }

    /// A step record that does not cover every patch of the recording is refused. A record
    /// without patch classes is taken: its controller does not classify patches (the
    /// baseline reflex of `arns compare`, a controller of one's own), so no patch lane or
    /// class colour is recorded for it.
    pub(crate) fn check(&self, rec: &StepRecord<'_>) -> Result<(), RecordError> {
        let n = self.names.len();
        let classes = rec.patch_classes.len();
        if (classes > 0 && classes < n) || rec.patches.len() < n {
            return Err(RecordError::ShortRecord {
                what: format!(
                    "{} patch classes and {} patch readings for the {n} patches of the recording",
                    rec.patch_classes.len(),
                    rec.patches.len()
                ),
            });
        }
        if let Some(c) = rec.skin_contacts.iter().find(|c| c.patch >= n) {
            return Err(RecordError::ShortRecord {
                what: format!(
                    "a skin contact of patch {}, the recording has {n} patches",
                    c.patch
                ),
            });
        }
        Ok(())
    }

    /// Sends the buffered contacts (points, then arrows); the number of sends.
    pub(crate) fn send(&mut self, stream: &RecordingStream) -> Result<u64, RecordError> {
        let c = &self.contacts;
        if c.times.is_empty() {
            return Ok(0);
        }
        let index = || index_columns(c.times.iter().copied());
        let names = &self.names;
        stream.send_columns(
            self.points_path.clone(),
            index(),
            Points3D::update_fields()
                .with_positions(c.points.iter().copied())
                .with_colors(c.colors.iter().copied())
                .with_labels(
                    c.patches
                        .iter()
                        .map(|&p| names.get(p).map_or("", String::as_str)),
                )
                .columns(c.lengths.iter().copied())?,
        )?;
        // The arrow ends at the contact point: it points along the force on the robot and
        // stays outside the pad (from the point it would run inside the link).
        stream.send_columns(
            self.forces_path.clone(),
            index(),
            Arrows3D::update_fields()
                .with_vectors(c.vectors.iter().copied())
                .with_origins(
                    c.points
                        .iter()
                        .zip(&c.vectors)
                        .map(|(p, v)| [p[0] - v[0], p[1] - v[1], p[2] - v[2]]),
                )
                .with_colors(c.colors.iter().copied())
                .columns(c.lengths.iter().copied())?,
        )?;
        self.contacts.clear();
        Ok(2)
    }
}

/// Sends the class colour of each of the lane's pads at the lane's buffered changes (one
/// row per change); the number of sends. Opaque, whatever the geom's own alpha: through a
/// translucent pad the link's colour would mix into the class's.
pub(crate) fn send_pad_colors(
    stream: &RecordingStream,
    lane: &mut LaneBuffer,
) -> Result<u64, RecordError> {
    let mut sends = 0;
    if !lane.classes.is_empty() {
        for pad in &lane.pads {
            let colors: Vec<Color> = lane.classes.iter().map(|&c| class_color(c)).collect();
            let column = colors
                .try_serialized(pad.colors.clone())?
                .partitioned(std::iter::repeat_n(1, colors.len()))?;
            stream.send_columns(
                pad.path.clone(),
                index_columns(lane.times.iter().copied()),
                [column],
            )?;
            sends += 1;
        }
    }
    lane.classes.clear();
    Ok(sends)
}

/// For a run without patch classes: each pad's own colour, once, at `t_s` (its static row has
/// none, and a shape without a colour gets an arbitrary one from the viewer); the number of
/// sends.
pub(crate) fn send_own_colors(
    stream: &RecordingStream,
    t_s: f64,
    lanes: &[LaneBuffer],
) -> Result<u64, RecordError> {
    let mut sends = 0;
    for pad in lanes.iter().flat_map(|l| &l.pads) {
        let column = vec![pad.own]
            .try_serialized(pad.colors.clone())?
            .partitioned([1])?;
        stream.send_columns(pad.path.clone(), index_columns([t_s].into_iter()), [column])?;
        sends += 1;
    }
    Ok(sends)
}

/// Entity of a skin patch's pain lane: `pain/patches/<name>`.
pub fn patch_lane_entity(name: &str) -> EntityPath {
    EntityPath::from(ENTITY_PATCH_LANES)
        .join(&EntityPath::new(vec![::rerun::EntityPathPart::from(name)]))
}
