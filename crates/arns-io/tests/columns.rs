//! In-memory columns (`replay_columns`, the Python binding's arrays) replay like the CSV file
//! of the same values and reject bad values with the CSV reader's messages.

use arns_core::ArnsConfig;
use arns_io::replay::{self, Columns, ReplayError, Row, StimulusReader};

fn csv_rows(text: &str) -> Result<Vec<Row>, ReplayError> {
    let mut r = StimulusReader::new(text.as_bytes(), "in.csv")?;
    let mut rows = Vec::new();
    replay::replay(&mut r, &ArnsConfig::default(), |row| {
        rows.push(*row);
        Ok(())
    })?;
    Ok(rows)
}

fn column_rows(cols: &Columns<'_>) -> Result<Vec<Row>, ReplayError> {
    let mut rows = Vec::new();
    replay::replay_columns(cols, &ArnsConfig::default(), "stimulus", |row| {
        rows.push(*row);
        Ok(())
    })?;
    Ok(rows)
}

#[test]
fn columns_give_the_rows_of_the_same_csv() {
    // A press and release at 1 kHz with a thermal ramp: spikes, ξ and the classes move.
    let n = 400;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let d: Vec<f64> = (0..n)
        .map(|i| (1.2e-3 * (std::f64::consts::PI * i as f64 / 300.0).sin()).max(0.0))
        .collect();
    let r = vec![0.1; n];
    let a: Vec<f64> = (0..n).map(|i| 1700.0 + i as f64).collect();
    let mut text = String::from("t,depth_m,radius_m,t_ac\n");
    for i in 0..n {
        text.push_str(&format!("{:?},{:?},{:?},{:?}\n", t[i], d[i], r[i], a[i]));
    }
    let want = csv_rows(&text).unwrap();
    let got = column_rows(&Columns {
        t: &t,
        depth_m: &d,
        radius_m: Some(&r),
        t_ac: Some(&a),
    })
    .unwrap();
    assert_eq!(got, want);
    assert!(want.iter().any(|w| w.pain_class.as_number() > 1));
    assert!(want.iter().any(|w| w.thermal_class.as_number() == 2));
}

#[test]
fn bad_values_carry_the_csv_messages_with_the_row() {
    let t = [0.0, 0.001, 0.002, 0.003];
    let cases: [(&[f64], &[f64], &str); 3] = [
        (
            &t,
            &[0.0, 0.0, -1e-4, 0.0],
            "stimulus: row 2, column `depth_m`: -0.0001 m is negative, expected a penetration depth >= 0 m",
        ),
        (
            &[0.0, 0.001, 0.001, 0.003],
            &[0.0; 4],
            "stimulus: row 2, column `t`: t = 0.001 s is not after the previous t = 0.001 s, expected strictly increasing times",
        ),
        (
            &t,
            &[0.0, f64::NAN, 0.0, 0.0],
            "stimulus: row 1, column `depth_m`: NaN is not finite, expected a finite number",
        ),
    ];
    for (t, d, want) in cases {
        let e = column_rows(&Columns {
            t,
            depth_m: d,
            radius_m: None,
            t_ac: None,
        })
        .unwrap_err();
        assert_eq!(e.to_string(), want);
        assert!(e.is_bad_input());
    }
    let e = column_rows(&Columns {
        t: &t,
        depth_m: &t[..3],
        radius_m: None,
        t_ac: None,
    })
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "stimulus: column `depth_m` has 3 rows, expected 4 (as `t`)"
    );
}
