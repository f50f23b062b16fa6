//! Unit tests of the sweep: paths, value lists, shards.
use super::*;
use serde_json::json;

#[test]
fn paths_become_json_pointers() {
    let p = JsonPath::parse("arns.control.classes[1].k_q.p").unwrap();
    assert_eq!(p.pointer(), "/arns/control/classes/1/k_q/p");
    let odd = JsonPath::parse("a/b.c~d[0]").unwrap();
    assert_eq!(odd.pointer(), "/a~1b/c~0d/0");
    let v: Value = serde_json::json!({"a/b": {"c~d": [7]}});
    assert_eq!(odd.lookup(&v), Ok(&serde_json::json!(7)));
}

#[test]
fn paths_parse_and_render() {
    let p = JsonPath::parse("arns.control.classes[1].k_q.p").unwrap();
    assert_eq!(p.segments().len(), 6);
    assert_eq!(p.segments()[3], Segment::Index(1));
    assert_eq!(p.to_string(), "arns.control.classes[1].k_q.p");
    let m = JsonPath::parse("a[0][2].b").unwrap();
    assert_eq!(m.to_string(), "a[0][2].b");
    for bad in [
        "", ".a", "a.", "a..b", "a[x]", "a[1", "a]", "[0]", "a[0]b", "a[-1]",
    ] {
        assert!(JsonPath::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn lookup_names_the_nearest_prefix() {
    let v = json!({"a": {"b": [1, 2], "c": 3}});
    let e = JsonPath::parse("a.x.y").unwrap().lookup(&v).unwrap_err();
    assert_eq!(e.0, "a");
    assert!(
        e.1.contains("no key `x`") && e.1.contains("b, c"),
        "{}",
        e.1
    );
    let e = JsonPath::parse("a.b[5]").unwrap().lookup(&v).unwrap_err();
    assert_eq!(e.0, "a.b");
    assert!(e.1.contains("2 element"), "{}", e.1);
    let e = JsonPath::parse("a.c.d").unwrap().lookup(&v).unwrap_err();
    assert_eq!(e.0, "a.c");
    assert!(e.1.contains("a number"), "{}", e.1);
    assert_eq!(
        JsonPath::parse("a.b[1]").unwrap().lookup(&v).unwrap(),
        &json!(2)
    );
}

#[test]
fn values_split_outside_brackets_and_strings() {
    let a = Axis::parse(r#"x=0.01, 2e-3,[1,2],{"p":1,"r":2},"a,b",one_dof.xml,null"#).unwrap();
    assert_eq!(
        a.values,
        vec![
            json!(0.01),
            json!(2e-3),
            json!([1, 2]),
            json!({"p": 1, "r": 2}),
            json!("a,b"),
            json!("one_dof.xml"),
            Value::Null
        ]
    );
    for bad in [
        "x", "x=", "x=1,,2", "x=1,", "x=[1,2", "x=\"a", "x=1]", "x={a}", "..=1",
    ] {
        assert!(Axis::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn shards_parse_and_partition() {
    let s = Shard::parse("1/4").unwrap();
    assert_eq!((s.index, s.count), (1, 4));
    assert!(s.includes(5) && !s.includes(4));
    assert_eq!(s.index_file(), "sweep.shard-1-of-4.json");
    for bad in ["", "1", "4/4", "5/4", "0/0", "-1/2", "a/2", "1/b", "1/2/3"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn overlap() {
    let a = JsonPath::parse("a.b").unwrap();
    assert!(a.overlaps(&JsonPath::parse("a.b.c").unwrap()));
    assert!(a.overlaps(&JsonPath::parse("a.b").unwrap()));
    assert!(!a.overlaps(&JsonPath::parse("a.c").unwrap()));
}
