//! The stimulus reader on the inputs a user's logger or spreadsheet writes: line ends, quoting,
//! a byte-order mark, blank lines, and the line numbers its errors name.

use arns_io::replay::{ReplayError, Sample, StimulusReader};

fn read_all(text: &str) -> Result<Vec<Sample>, ReplayError> {
    let mut r = StimulusReader::new(text.as_bytes(), "in.csv")?;
    let mut out = Vec::new();
    while let Some(s) = r.next_sample()? {
        out.push(s);
    }
    Ok(out)
}

fn line_of(e: &ReplayError) -> u64 {
    match e {
        ReplayError::Line { line, .. } | ReplayError::Value { line, .. } => *line,
        other => panic!("not a line error: {other}"),
    }
}

#[test]
fn crlf_quotes_bom_and_spaces_read_like_plain_lf() {
    let plain = read_all("t,depth_m\n0,0\n0.001,0.0002\n").unwrap();
    for text in [
        "t,depth_m\r\n0,0\r\n0.001,0.0002\r\n",
        "\u{feff}t,depth_m\n0,0\n0.001,0.0002\n",
        "\"t\",\"depth_m\"\n\"0\",\"0\"\n\"0.001\",\"0.0002\"\n",
        " t , depth_m \n 0 , 0 \n0.001 ,0.0002",
    ] {
        assert_eq!(read_all(text).unwrap(), plain, "{text:?}");
    }
    assert_eq!(plain[1].depth_m, 0.0002);
}

#[test]
fn errors_name_the_line_of_the_row_with_or_without_a_final_line_end() {
    for text in [
        "t,depth_m\n0,0\n0.001,0\n0.002,-1\n",
        "t,depth_m\n0,0\n0.001,0\n0.002,-1",
    ] {
        let e = read_all(text).unwrap_err();
        assert_eq!(line_of(&e), 4, "{e}");
        assert!(e.to_string().contains("negative"), "{e}");
    }
}

#[test]
fn blank_lines_end_the_data_and_a_row_after_them_is_an_error_naming_the_first_blank() {
    // Trailing blank lines (empty or spaces) are fine.
    assert_eq!(
        read_all("t,depth_m\n0,0\n0.001,0\n\n  \n").unwrap().len(),
        2
    );
    for (text, blank, data) in [
        ("t,depth_m\n0,0\n\n0.001,0\n", 3, 4),
        ("t,depth_m\n0,0\n\n\n0.001,0", 3, 5),
        ("t,depth_m\n0,0\n   \n0.001,0\n", 3, 4),
    ] {
        let e = read_all(text).unwrap_err();
        assert_eq!(line_of(&e), blank, "{text:?}: {e}");
        let want = format!("blank line followed by data at line {data}");
        assert!(e.to_string().contains(&want), "{text:?}: {e}");
    }
}

#[test]
fn invalid_utf8_is_a_line_error() {
    let bytes = b"t,depth_m\n0,0\n0.001,\xff\n";
    let mut r = StimulusReader::new(&bytes[..], "in.csv").unwrap();
    assert!(r.next_sample().unwrap().is_some());
    let e = r.next_sample().unwrap_err();
    assert_eq!(line_of(&e), 3, "{e}");
    assert!(e.to_string().contains("not valid UTF-8"), "{e}");
}

#[test]
fn field_count_errors_name_the_missing_or_extra_column() {
    let e = read_all("t,depth_m,t_ac\n0,0\n").unwrap_err();
    assert_eq!(line_of(&e), 2);
    assert!(e.to_string().contains("column `t_ac` missing"), "{e}");
    let e = read_all("t,depth_m\n0,0,7\n").unwrap_err();
    assert!(e.to_string().contains("extra field 3 = `7`"), "{e}");
}
