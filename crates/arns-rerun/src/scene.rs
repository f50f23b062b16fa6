//! Static scene geometry: MuJoCo geoms described without MuJoCo, and how they are drawn.

use ::rerun::{
    AsComponents, Boxes3D, Capsules3D, Color, Cylinders3D, Ellipsoids3D, EntityPath,
    EntityPathPart, FillMode, Quaternion, RecordingStream, RecordingStreamResult, Transform3D,
};

/// MuJoCo geom type, restricted to what can be drawn from primitives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeomKind {
    /// Infinite (or finite) plane in the geom's xy plane: `size = [half_x, half_y, grid spacing]`,
    /// a zero half-extent meaning infinite. Drawn as a 1 mm thick box below z = 0 (4 m × 4 m when
    /// infinite).
    Plane,
    /// `size[0]` = radius.
    Sphere,
    /// Centred on the geom origin along its z axis: `size[0]` = radius, `size[1]` = half-length
    /// of the cylindrical part.
    Capsule,
    /// `size` = the three semi-axes.
    Ellipsoid,
    /// Centred along z: `size[0]` = radius, `size[1]` = half-length.
    Cylinder,
    /// `size` = half-sizes along x, y, z.
    Box,
}

/// One geom, in its body's frame, with MuJoCo semantics (metres).
#[derive(Debug, Clone, PartialEq)]
pub struct Geom {
    /// Geom name (MuJoCo name, or `geom<id>` when unnamed). Unique within the body.
    pub name: String,
    pub kind: GeomKind,
    /// MuJoCo `geom_size`, metres; meaning depends on [`GeomKind`].
    pub size: [f64; 3],
    /// Position in the body frame, metres (MuJoCo `geom_pos`).
    pub pos_in_body: [f64; 3],
    /// Orientation in the body frame, **w x y z** (MuJoCo `geom_quat`).
    pub quat_in_body_wxyz: [f64; 4],
    /// Linear RGBA in 0..=1 (MuJoCo `geom_rgba`).
    pub rgba: [f32; 4],
}

/// All drawable geoms of one body.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyGeoms {
    /// MuJoCo body id: indexes `StepRecord::xpos` (×3) and `StepRecord::xquat` (×4).
    pub body_id: usize,
    /// Body name (MuJoCo name, or `body<id>` when unnamed). Unique within the scene.
    pub name: String,
    pub geoms: Vec<Geom>,
}

/// What the 3D view draws: one entry per body that has at least one drawable geom.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneGeometry {
    pub bodies: Vec<BodyGeoms>,
    /// Bodies the 3D view opens on in close-up, with the contact (the tissue's body and its
    /// parent link); empty: the whole scene only.
    pub focus: Vec<String>,
}

impl SceneGeometry {
    /// Entity path of a body: `world/bodies/<body>` (the body's world pose is logged here).
    pub fn body_entity(body_name: &str) -> EntityPath {
        EntityPath::new(vec![
            EntityPathPart::from("world"),
            EntityPathPart::from("bodies"),
            EntityPathPart::from(body_name),
        ])
    }

    /// Builds the scene from the model: every body with a drawable geom. Skipped: height fields,
    /// meshes (no mesh data is carried), fully transparent geoms, and visual-only geoms
    /// (`contype = conaffinity = 0`) that duplicate a collision geom of the same body (same
    /// type, size and placement).
    pub fn from_model(model: &mujoco::Model) -> Self {
        super::from_model::from_model_impl(model)
    }

    /// Logs every geom as a static primitive under `<root>/world/bodies/<body>/<geom>`, with
    /// its in-body placement as a static `Transform3D` on the geom entity.
    pub(crate) fn log_static(
        &self,
        rec: &RecordingStream,
        root: &EntityPath,
    ) -> RecordingStreamResult<()> {
        for body in &self.bodies {
            let body_path = root.join(&Self::body_entity(&body.name));
            for geom in &body.geoms {
                let path = body_path.join(&EntityPath::new(vec![EntityPathPart::from(
                    geom.name.as_str(),
                )]));
                let body_from_geom = Transform3D::from_translation_rotation(
                    to_f32(geom.pos_in_body),
                    quaternion_from_wxyz(geom.quat_in_body_wxyz),
                );
                // One row holding both, so the geom entity is one static chunk (two rows with
                // different components would become two chunks in no fixed order).
                rec.log_static(path, &[Box::new(body_from_geom), primitive(geom)])?;
            }
        }
        Ok(())
    }
}

/// The geom's shape and colour as a static archetype.
fn primitive(geom: &Geom) -> Box<dyn AsComponents> {
    let [r, g, b, a] = geom.rgba.map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8);
    let color = Color::from_unmultiplied_rgba(r, g, b, a);
    let s = to_f32(geom.size);
    match geom.kind {
        GeomKind::Sphere => Box::new(
            Ellipsoids3D::from_half_sizes([[s[0], s[0], s[0]]])
                .with_colors([color])
                .with_fill_mode(FillMode::Solid),
        ),
        GeomKind::Ellipsoid => Box::new(
            Ellipsoids3D::from_half_sizes([s])
                .with_colors([color])
                .with_fill_mode(FillMode::Solid),
        ),
        // Rerun capsules run from 0 to L along +z; MuJoCo's are centred: shift by −L/2.
        GeomKind::Capsule => Box::new(
            Capsules3D::from_lengths_and_radii([2.0 * s[1]], [s[0]])
                .with_translations([[0.0, 0.0, -s[1]]])
                .with_colors([color])
                .with_fill_mode(FillMode::Solid),
        ),
        GeomKind::Cylinder => Box::new(
            Cylinders3D::from_lengths_and_radii([2.0 * s[1]], [s[0]])
                .with_colors([color])
                .with_fill_mode(FillMode::Solid),
        ),
        GeomKind::Box => Box::new(
            Boxes3D::from_half_sizes([s])
                .with_colors([color])
                .with_fill_mode(FillMode::Solid),
        ),
        GeomKind::Plane => {
            const INFINITE_HALF_EXTENT_M: f32 = 2.0;
            const HALF_THICKNESS_M: f32 = 0.0005;
            let hx = if s[0] > 0.0 {
                s[0]
            } else {
                INFINITE_HALF_EXTENT_M
            };
            let hy = if s[1] > 0.0 {
                s[1]
            } else {
                INFINITE_HALF_EXTENT_M
            };
            Box::new(
                Boxes3D::from_centers_and_half_sizes(
                    [[0.0, 0.0, -HALF_THICKNESS_M]],
                    [[hx, hy, HALF_THICKNESS_M]],
                )
                .with_colors([color])
                .with_fill_mode(FillMode::Solid),
            )
        }
    }
}

pub(crate) fn to_f32(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// MuJoCo quaternions are **w x y z**; Rerun's are x y z w.
pub(crate) fn quaternion_from_wxyz(q: [f64; 4]) -> Quaternion {
    Quaternion::from_xyzw([q[1] as f32, q[2] as f32, q[3] as f32, q[0] as f32])
}

/// Whether a visual-only geom duplicates `other` (same shape and placement).
fn same_shape_and_placement(a: &Geom, b: &Geom) -> bool {
    const TOL: f64 = 1e-9;
    let close = |x: &[f64], y: &[f64]| x.iter().zip(y).all(|(p, q)| (p - q).abs() <= TOL);
    a.kind == b.kind
        && close(&a.size, &b.size)
        && close(&a.pos_in_body, &b.pos_in_body)
        && close(&a.quat_in_body_wxyz, &b.quat_in_body_wxyz)
}

/// A geom as read from a model, before filtering.
#[derive(Debug, Clone)]
pub(crate) struct RawGeom {
    pub body_id: usize,
    pub geom: Geom,
    pub visual_only: bool,
}

/// Groups raw geoms by body and applies the filters of [`SceneGeometry::from_model`].
pub(crate) fn assemble(body_names: Vec<String>, raw: Vec<RawGeom>) -> SceneGeometry {
    let mut bodies: Vec<BodyGeoms> = body_names
        .into_iter()
        .enumerate()
        .map(|(body_id, name)| BodyGeoms {
            body_id,
            name,
            geoms: Vec::new(),
        })
        .collect();
    let collision: Vec<&RawGeom> = raw.iter().filter(|g| !g.visual_only).collect();
    for g in &raw {
        if g.geom.rgba[3] <= 0.0 {
            continue;
        }
        if g.visual_only
            && collision
                .iter()
                .any(|c| c.body_id == g.body_id && same_shape_and_placement(&c.geom, &g.geom))
        {
            continue;
        }
        if let Some(body) = bodies.get_mut(g.body_id) {
            body.geoms.push(g.geom.clone());
        }
    }
    bodies.retain(|b| !b.geoms.is_empty());
    SceneGeometry {
        bodies,
        focus: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g(name: &str, kind: GeomKind, rgba_a: f32) -> Geom {
        Geom {
            name: name.into(),
            kind,
            size: [0.05, 0.1, 0.0],
            pos_in_body: [0.0, 0.0, 0.1],
            quat_in_body_wxyz: [1.0, 0.0, 0.0, 0.0],
            rgba: [0.5, 0.5, 0.5, rgba_a],
        }
    }

    #[test]
    fn visual_duplicates_transparent_geoms_and_empty_bodies_are_skipped() {
        let raw = vec![
            RawGeom {
                body_id: 1,
                geom: g("collision", GeomKind::Capsule, 1.0),
                visual_only: false,
            },
            RawGeom {
                body_id: 1,
                geom: g("visual_dup", GeomKind::Capsule, 1.0),
                visual_only: true,
            },
            RawGeom {
                body_id: 1,
                geom: g("marker", GeomKind::Sphere, 1.0),
                visual_only: true,
            },
            RawGeom {
                body_id: 2,
                geom: g("hidden", GeomKind::Box, 0.0),
                visual_only: false,
            },
            // Same shape on another body is not a duplicate.
            RawGeom {
                body_id: 3,
                geom: g("visual", GeomKind::Capsule, 1.0),
                visual_only: true,
            },
        ];
        let names = ["world", "a", "b", "c"].map(String::from).to_vec();
        let scene = assemble(names, raw);
        let got: Vec<(usize, &str, Vec<&str>)> = scene
            .bodies
            .iter()
            .map(|b| {
                (
                    b.body_id,
                    b.name.as_str(),
                    b.geoms.iter().map(|g| g.name.as_str()).collect(),
                )
            })
            .collect();
        assert_eq!(
            got,
            [
                (1, "a", vec!["collision", "marker"]),
                (3, "c", vec!["visual"])
            ]
        );
    }

    #[test]
    fn mujoco_wxyz_quaternion_becomes_rerun_xyzw() {
        let q = quaternion_from_wxyz([0.5, 0.1, 0.2, 0.3]);
        assert_eq!(q.xyzw(), [0.1, 0.2, 0.3, 0.5]);
    }
}
