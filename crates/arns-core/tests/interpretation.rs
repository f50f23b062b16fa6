//! Reflex graph (Fig. 6) and thermal class (Sec. IV-B).

use arns_core::config::{ArnsConfig, InterpretationConfig, ThermalConfig};
use arns_core::interpretation::{PainInterpreter, ThermalMonitor};
use arns_core::{Channel, PainClass, Perception, SpikeState, ThermalClass};

fn p(v: f64) -> SpikeState {
    SpikeState::from_channel(Channel::P, v)
}

#[test]
fn class_numbers_are_one_based() {
    assert_eq!(PainClass::I.as_number(), 1);
    assert_eq!(PainClass::IV.as_number(), 4);
    assert_eq!(ThermalClass::Normal.as_number(), 1);
    assert_eq!(ThermalClass::Hot.as_number(), 2);
    for n in 0..=255u8 {
        let pain = PainClass::from_number(n).map(PainClass::as_number);
        assert_eq!(pain, (1..=4).contains(&n).then_some(n), "pain {n}");
        let thermal = ThermalClass::from_number(n).map(ThermalClass::as_number);
        assert_eq!(thermal, (1..=2).contains(&n).then_some(n), "thermal {n}");
    }
}

#[test]
fn classes_read_as_numerals_and_words_and_serialize_as_their_numbers() {
    let names: Vec<String> = [PainClass::I, PainClass::II, PainClass::III, PainClass::IV]
        .iter()
        .map(ToString::to_string)
        .collect();
    assert_eq!(names, ["I", "II", "III", "IV"]);
    assert_eq!(ThermalClass::Normal.to_string(), "normal");
    assert_eq!(ThermalClass::Hot.to_string(), "hot");
    assert_eq!("III".parse::<PainClass>(), Ok(PainClass::III));
    assert_eq!("hot".parse::<ThermalClass>(), Ok(ThermalClass::Hot));
    assert!("V".parse::<PainClass>().is_err());
    // Traces and summaries store numbers.
    assert_eq!(serde_json::to_string(&PainClass::III).unwrap(), "3");
    assert_eq!(serde_json::to_string(&ThermalClass::Hot).unwrap(), "2");
    assert_eq!(
        serde_json::from_str::<PainClass>("4").unwrap(),
        PainClass::IV
    );
    let err = |json: &str, thermal: bool| {
        let e = if thermal {
            serde_json::from_str::<ThermalClass>(json).map(|_| ())
        } else {
            serde_json::from_str::<PainClass>(json).map(|_| ())
        };
        e.unwrap_err().to_string()
    };
    let e = err("5", false);
    assert!(
        e.contains("5 is not a pain class number (expected 1..=4)"),
        "{e}"
    );
    let e = err("0", true);
    assert!(
        e.contains("0 is not a thermal class number (expected 1..=2)"),
        "{e}"
    );
}

#[test]
fn channel_json_and_display_names_agree_for_every_channel() {
    assert_eq!(Channel::COUNT, Channel::ALL.len());
    let names: Vec<&str> = Channel::ALL.iter().map(|c| c.name()).collect();
    assert_eq!(names, ["p", "r", "r_v", "xi"], "Eq. (14) order");
    for (i, &c) in Channel::ALL.iter().enumerate() {
        assert_eq!(c.index(), i);
        assert_eq!(
            serde_json::to_string(&c).unwrap(),
            format!("\"{}\"", c.name())
        );
        assert_eq!(c.to_string(), c.name());
        let back: Channel = serde_json::from_str(&format!("\"{c}\"")).unwrap();
        assert_eq!(back, c);
    }
}

#[test]
fn class_rises_never_steps_down_and_returns_to_i_only_after_recovery() {
    // Default thresholds on p: s1 = 5, s2 = 30, s3 = 120.
    let mut g = PainInterpreter::new(&InterpretationConfig::default());
    assert_eq!(g.update(&p(0.0), true), PainClass::I);
    assert_eq!(g.update(&p(40.0), false), PainClass::III);
    // p = 10 alone would be class II: stays III (no step down), even if "recovered" is claimed.
    assert_eq!(g.level(&p(10.0)), PainClass::II);
    assert_eq!(g.update(&p(10.0), true), PainClass::III);
    // s = 0 but not yet recovered: still III.
    assert_eq!(g.update(&p(0.0), false), PainClass::III);
    // Full recovery: back to I.
    assert_eq!(g.update(&p(0.0), true), PainClass::I);
}

#[test]
fn class_iv_latches_until_reset() {
    let mut g = PainInterpreter::new(&InterpretationConfig::default());
    assert_eq!(g.update(&p(130.0), false), PainClass::IV);
    for _ in 0..10 {
        assert_eq!(g.update(&p(0.0), true), PainClass::IV);
    }
    g.reset();
    assert_eq!(g.update(&p(0.0), true), PainClass::I);
}

#[test]
fn perception_replay_stays_iii_until_s_is_zero() {
    let cfg = ArnsConfig::default();
    let mut per = Perception::new(&cfg, 1, 1e-3).unwrap();
    // Press to δ = 3 mm (per layer δ* = b1 + 2·1 mm = 4 mm, p = r(4 mm) ≈ 51.0 ≥ 30 → III),
    // then ease to 0.5 mm (δ* = 1 mm, p = r(1 mm) ≈ 6.25: class II alone), then release.
    let mut classes = Vec::new();
    for k in 0..8000 {
        let d = if k < 300 {
            1e-5 * k as f64
        } else if k < 550 {
            0.003 - 1e-5 * (k - 300) as f64
        } else {
            0.0
        };
        let o = per.step(d, 0.1, 0.0);
        classes.push((o.pain, o.spikes));
    }
    assert_eq!(classes[299].0, PainClass::III);
    assert_eq!(classes[549].0, PainClass::III); // p alone → II, but no step down
                                                // After release ξ still > 0 for a while: III; once s = 0, I.
    let first_zero = (550..8000)
        .find(|&k| classes[k].1.is_zero())
        .expect("s returns to 0");
    assert!(first_zero > 550, "ξ outlives the contact");
    assert_eq!(classes[first_zero - 1].0, PainClass::III);
    assert_eq!(classes[first_zero].0, PainClass::I);
}

#[test]
fn thermal_hot_on_crossing_h_and_recovers_after_4s_hold() {
    let dt = 0.01;
    let mut t = ThermalMonitor::new(&ThermalConfig::default(), dt);
    for _ in 0..10 {
        assert_eq!(t.update(1900.0), ThermalClass::Normal);
    }
    // 1920 is not above H = 1920.
    assert_eq!(t.update(1920.0), ThermalClass::Normal);
    assert_eq!(t.update(1930.0), ThermalClass::Hot);
    assert!(t.just_entered());
    for _ in 0..50 {
        assert_eq!(t.update(1930.0), ThermalClass::Hot);
    }
    assert!(!t.just_entered());
    // 2 s below H, then above again: the 4 s wait restarts.
    for _ in 0..200 {
        assert_eq!(t.update(1900.0), ThermalClass::Hot);
    }
    assert_eq!(t.update(1950.0), ThermalClass::Hot);
    // 4 s = 400 steps of 10 ms below H: Hot for 399, Normal at the 400th.
    for _ in 0..399 {
        assert_eq!(t.update(1900.0), ThermalClass::Hot);
    }
    assert_eq!(t.update(1900.0), ThermalClass::Normal);
}
