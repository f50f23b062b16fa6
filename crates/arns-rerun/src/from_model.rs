//! [`super::SceneGeometry::from_model`] and [`super::SceneGeometry::from_prepared`]: the only
//! place this recorder touches MuJoCo.

use harness::prepare::Prepared;
use mujoco::{GeomType, Model, ObjType};

use super::scene::{assemble, Geom, GeomKind, RawGeom, SceneGeometry, SkinPatch};

/// A body's name in the scene (`body<id>` when unnamed).
fn body_name(model: &Model, b: usize) -> String {
    model
        .id_to_name(ObjType::Body, b)
        .map_or_else(|| format!("body{b}"), str::to_owned)
}

/// A geom's name in the scene (`geom<id>` when unnamed).
fn geom_name(model: &Model, g: usize) -> String {
    model
        .id_to_name(ObjType::Geom, g)
        .map_or_else(|| format!("geom{g}"), str::to_owned)
}

fn from_model_impl(model: &Model) -> SceneGeometry {
    let body_names = (0..model.nbody()).map(|b| body_name(model, b)).collect();
    let raw = (0..model.ngeom())
        .filter_map(|g| {
            let kind = match model.geom_type(g) {
                GeomType::Plane => GeomKind::Plane,
                GeomType::Sphere => GeomKind::Sphere,
                GeomType::Capsule => GeomKind::Capsule,
                GeomType::Ellipsoid => GeomKind::Ellipsoid,
                GeomType::Cylinder => GeomKind::Cylinder,
                GeomType::Box => GeomKind::Box,
                GeomType::Hfield | GeomType::Mesh | GeomType::Other(_) => return None,
            };
            Some(RawGeom {
                body_id: model.geom_body(g),
                visual_only: model.geom_contype(g) == 0 && model.geom_conaffinity(g) == 0,
                geom: Geom {
                    name: geom_name(model, g),
                    kind,
                    size: model.geom_size(g),
                    pos_in_body: model.geom_pos(g),
                    quat_in_body_wxyz: model.geom_quat(g),
                    rgba: model.geom_rgba(g),
                },
            })
        })
        .collect();
    assemble(body_names, raw)
}

fn from_prepared_impl(prep: &Prepared) -> SceneGeometry {
    let m = &prep.model;
    let mut scene = from_model_impl(m);
    let drawn = |body: &str, geom: &str| {
        scene
            .bodies
            .iter()
            .any(|b| b.name == body && b.geoms.iter().any(|g| g.name == geom))
    };
    // `robot.patches` is a map by name and the sensor numbers its patches in that order; the
    // fingertip form (no `robot.patches`) has no skin entities.
    let patches = prep
        .scenario
        .robot
        .patches
        .iter()
        .zip(prep.patch_geoms())
        .map(|((name, def), geoms)| SkinPatch {
            name: name.clone(),
            geoms: geoms
                .iter()
                .map(|&g| (body_name(m, m.geom_body(g)), geom_name(m, g)))
                .filter(|(b, g)| drawn(b, g))
                .collect(),
            max_contacts: def.max_contacts,
        })
        .collect();
    scene.patches = patches;
    scene
}

impl SceneGeometry {
    /// Builds the scene from the model: every body with a drawable geom. Skipped: height fields,
    /// meshes (no mesh data is carried), fully transparent geoms, and visual-only geoms
    /// (`contype = conaffinity = 0`) that duplicate a collision geom of the same body (same
    /// type, size and placement). No skin patches (see [`SceneGeometry::from_prepared`]).
    pub fn from_model(model: &mujoco::Model) -> Self {
        from_model_impl(model)
    }

    /// [`SceneGeometry::from_model`] of a prepared run's model, with its skin patches
    /// (`robot.patches`; none for the fingertip of `robot.tissue_geoms`) and their geoms.
    pub fn from_prepared(prep: &harness::prepare::Prepared) -> Self {
        from_prepared_impl(prep)
    }
}
