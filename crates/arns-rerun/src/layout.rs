//! The blueprint sent with every recording, so the first view needs no arranging.

use ::rerun::blueprint::{
    Blueprint, ContainerLike, Horizontal, Spatial3DView, StateTimelineView, Tabs, TextLogView,
    TimePanel, TimeSeriesView, Vertical,
};

use super::{SceneGeometry, ENTITY_CONTACT, ENTITY_EVENTS, TIMELINE_SIM_TIME};

/// 3D view on the left; on the right, stacked: spiking state, contact, pain classes (plot, and
/// the lanes in a second tab), joints q/q_d, stiffness, torques, and at the bottom the event
/// log beside one tab each for T_AC and the saturation count. Quantities of different units and scales never
/// share an axis: the contact group's three series differ by ~10⁷ (m, N, Pa) and T_AC
/// (~1700 counts) would flatten the classes (1–4), so each has its own tab; every title names
/// its unit.
///
/// The 3D slot is two tabs: a close-up of the `focus` bodies (the tissue's body and its parent
/// link, the contact point and the force arrow; the default camera frames what a view holds,
/// and the whole scene is about 2 m across against a 2 cm fingertip) opened first, and the
/// whole robot and scene.
pub(super) fn blueprint(focus: &[String]) -> Blueprint {
    let ts = |name: &str, origin: &str| -> ContainerLike {
        TimeSeriesView::new(name).with_origin(origin).into()
    };
    let right = Vertical::new([
        ts(
            "Spiking state p, r, r_eff (count), r_v (count/s), ξ (–)",
            "signals/spikes",
        ),
        Tabs::new([
            ts("Contact force (N)", "signals/contact/force_n"),
            ts("Contact depth (m)", "signals/contact/depth_m"),
            ts("Contact stress (Pa)", "signals/contact/stress_pa"),
        ])
        .into(),
        // The class plot first: a time-series view spans the whole run on open, while 0.36's
        // state-timeline view opens at a fixed zoom (the first ~8.5 s of a 24 s run).
        Tabs::new([
            ts(
                "Pain class (1 = I … 4 = IV; thermal 1 normal, 2 hot)",
                "signals/pain",
            ),
            StateTimelineView::new("Pain lanes: mechanical I–IV, thermal normal/hot")
                .with_origin("pain")
                .into(),
        ])
        .into(),
        ts("Joints q / q_d (rad; m for a slider)", "signals/joints"),
        ts(
            "Stiffness K_d (N·m/rad; N/m for a slider)",
            "signals/stiffness",
        ),
        ts("Torques τ_ff / τ (N·m; N for a slider)", "signals/torque"),
        Horizontal::new([
            TextLogView::new("Events").with_origin(ENTITY_EVENTS).into(),
            Tabs::new([
                ts("Thermal signal T_AC (count)", "signals/thermal"),
                ts("Saturated joints (count)", "signals/safety"),
            ])
            .into(),
        ])
        .into(),
    ])
    .with_row_shares([1.0, 1.0, 0.8, 1.0, 1.0, 1.0, 1.0]);
    let robot: ContainerLike = Spatial3DView::new("Robot and scene")
        .with_origin("world")
        .into();
    let scene = if focus.is_empty() {
        robot
    } else {
        let contents = focus
            .iter()
            .map(|b| format!("+ {}/**", SceneGeometry::body_entity(b)))
            .chain([format!("+ {ENTITY_CONTACT}/**")]);
        Tabs::new([
            Spatial3DView::new("Tissue close-up")
                .with_origin("world")
                .with_contents(contents)
                .into(),
            robot,
        ])
        .into()
    };
    let root = Horizontal::new([scene, right.into()]).with_column_shares([0.45, 0.55]);
    Blueprint::new(root)
        .with_auto_views(false)
        .with_auto_layout(false)
        .with_time_panel(TimePanel::new().with_timeline(TIMELINE_SIM_TIME))
}
