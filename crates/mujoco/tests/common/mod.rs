//! Shared MJCF snippets and helpers for the integration tests.
#![allow(dead_code)]

use std::sync::Arc;

use mujoco::{Data, Model};

/// Loads an in-memory MJCF, panicking with MuJoCo's message on failure (tests only).
pub fn load(xml: &str) -> Arc<Model> {
    match Model::from_xml_str(xml) {
        Ok(m) => Arc::new(m),
        Err(e) => panic!("test model failed to load: {e}"),
    }
}

pub fn data(model: &Arc<Model>) -> Data {
    Data::new(model.clone()).expect("mj_makeData")
}

/// Deterministic pseudo-random numbers in [-1, 1) (xorshift64*), no extra dependency.
#[derive(Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.max(1))
    }
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// Row-major 3×n matrix times n-vector.
pub fn mat3n_vec(j: &[f64], v: &[f64]) -> [f64; 3] {
    let n = v.len();
    let mut out = [0.0; 3];
    for (r, o) in out.iter_mut().enumerate() {
        *o = (0..n).map(|c| j[r * n + c] * v[c]).sum();
    }
    out
}

/// A 3-link chain with hinges about different axes; named for round-trip tests.
pub const CHAIN3: &str = r#"
<mujoco model="chain3">
  <option timestep="0.001" gravity="0 0 -9.81"/>
  <worldbody>
    <body name="link1" pos="0 0 1">
      <joint name="j1" type="hinge" axis="0 0 1"/>
      <geom name="g1" type="capsule" fromto="0 0 0 0.3 0 0" size="0.04" mass="2"/>
      <body name="link2" pos="0.3 0 0">
        <joint name="j2" type="hinge" axis="0 1 0" range="-90 90" limited="true"/>
        <geom name="g2" type="capsule" fromto="0 0 0 0.25 0 0" size="0.03" mass="1.5"/>
        <body name="link3" pos="0.25 0 0">
          <joint name="j3" type="hinge" axis="1 0 0"/>
          <geom name="g3" type="box" size="0.1 0.02 0.03" pos="0.1 0 0" mass="0.7"/>
          <site name="tip" pos="0.2 0.01 0"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="m1" joint="j1" ctrllimited="true" ctrlrange="-5 5"/>
    <motor name="m2" joint="j2"/>
  </actuator>
  <keyframe>
    <key name="bent" qpos="0.1 0.2 0.3"/>
  </keyframe>
</mujoco>
"#;
