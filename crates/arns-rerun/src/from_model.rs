//! [`super::SceneGeometry::from_model`]: the only place this recorder touches MuJoCo.

use mujoco::{GeomType, Model, ObjType};

use super::scene::{assemble, Geom, GeomKind, RawGeom, SceneGeometry};

pub(super) fn from_model_impl(model: &Model) -> SceneGeometry {
    let body_names = (0..model.nbody())
        .map(|b| {
            model
                .id_to_name(ObjType::Body, b)
                .map_or_else(|| format!("body{b}"), str::to_owned)
        })
        .collect();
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
                    name: model
                        .id_to_name(ObjType::Geom, g)
                        .map_or_else(|| format!("geom{g}"), str::to_owned),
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
