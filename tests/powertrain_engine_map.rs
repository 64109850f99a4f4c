//! The Powertrain's engine map file through the C API: missing, empty, non-numeric,
//! non-monotonic, ragged, as the `engine_map_file` parameter (a path or a file: URI) and as
//! `resources/engine_map.csv` of an unpacked FMU. Every broken file fails initialization with a
//! message naming the file, nothing panics, and after fmi2Reset with the shipped map the instance
//! runs. Writes results/conformance/engine_map.json.

mod common;

use std::path::Path;

use common::*;
use fmi2_ffi::fmi2Status::*;

/// The Powertrain's engine map: named by the String parameter `engine_map_file` or, when that is
/// empty, `resources/engine_map.csv`. Every broken file fails initialization with a message
/// naming the file; after fmi2Reset and a good map the instance works.
///
/// Long because one scenario: broken map after broken map on the same instance, then fmi2Reset and a good one.
#[test]
fn engine_map_file_missing_empty_non_numeric_non_monotonic() {
    let md = &dct_fmu::generated::powertrain::DESCRIPTION;
    let good = std::fs::read_to_string(format!("{REPO}/resources/Powertrain/engine_map.csv")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let header = good.lines().find(|l| l.starts_with("throttle_percent")).unwrap().to_owned();
    let data: Vec<&str> = good.lines().filter(|l| !l.starts_with('#') && !l.trim().is_empty()).skip(1).collect();
    let swap_rows = {
        let mut rows = data.clone();
        rows.swap(0, 1);
        format!("{header}\n{}\n", rows.join("\n"))
    };
    let mut speeds: Vec<&str> = header.split(',').collect();
    speeds.swap(1, 2);
    let cases: Vec<(&str, String, &str)> = vec![
        ("empty.csv", String::new(), "no data"),
        ("comments.csv", "# only a comment\n\n".into(), "no data"),
        ("non_numeric.csv", good.replacen(&data[1][..data[1].find(',').unwrap()], "abc", 1), "is not a finite number"),
        (
            "nan.csv",
            good.replacen(data[0], &format!("{},nan", &data[0][..data[0].rfind(',').unwrap()]), 1),
            "`nan` is not a finite number",
        ),
        ("throttle_not_monotonic.csv", swap_rows, "throttle axis must increase strictly"),
        (
            "speed_not_monotonic.csv",
            format!("{}\n{}\n", speeds.join(","), data.join("\n")),
            "speed axis must increase strictly",
        ),
        ("ragged.csv", format!("{header}\n{}\n{},1\n", data[0], data[1]), "cells, but the header row"),
        ("one_row.csv", format!("{header}\n{}\n", data[0]), "at least 2 throttle rows"),
        (
            "bad_header.csv",
            good.replacen(&header, &header.replacen("throttle_percent", "rpm", 1), 1),
            "throttle_percent",
        ),
    ];
    let mut n = 0u64;
    let check = |f: &Fmu, file: &str, expected: &str| {
        assert_eq!(f.init(), fmi2Error, "{file}: {:?}", f.records());
        let errors = f.errors().join("; ");
        assert!(errors.contains(file) && errors.contains(expected), "{file}: {errors}");
        assert!(f.panics().is_empty());
        // The standard allows fmi2Reset in the error state; with the shipped map it runs.
        assert_eq!(f.reset(), fmi2OK);
        assert_eq!(f.set_string(f.var("engine_map_file").value_reference, Some("")), fmi2OK);
        assert!(usable(f, false), "{file}: {:?}", f.records());
    };
    for (name, text, expected) in &cases {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        // As the parameter (a path, and a file: URI).
        for spec in [path.display().to_string(), file_uri(&path)] {
            let f = Fmu::new(md, "map");
            assert_eq!(f.set_string(f.var("engine_map_file").value_reference, Some(&spec)), fmi2OK);
            check(&f, name, expected);
            n += 1;
        }
        // As resources/engine_map.csv of an unpacked FMU.
        let resources = dir.path().join(format!("res-{name}"));
        std::fs::create_dir_all(&resources).unwrap();
        std::fs::write(resources.join("engine_map.csv"), text).unwrap();
        let f = Fmu::with_uri(md, "map-resource", Some(&file_uri(&resources)), false);
        assert_eq!(f.init(), fmi2Error, "{name} in resources");
        assert!(
            f.errors().join("; ").contains("engine_map.csv") && f.errors().join("; ").contains(expected),
            "{:?}",
            f.errors()
        );
        n += 1;
    }
    // Missing: a parameter naming no file, and a resources folder without the map.
    let missing = dir.path().join("no_such_map.csv");
    let f = Fmu::new(md, "missing");
    assert_eq!(f.set_string(f.var("engine_map_file").value_reference, Some(&missing.display().to_string())), fmi2OK);
    check(&f, "no_such_map.csv", "cannot be read");
    let f = Fmu::with_uri(md, "missing-resource", Some(&file_uri(&dir.path().join("empty-resources"))), false);
    assert_eq!(f.init(), fmi2Error);
    let expected = Path::new("empty-resources").join("engine_map.csv").display().to_string();
    assert!(f.errors().join("; ").contains(&expected), "{:?}", f.errors());
    // A directory, a remote URI and a broken %-escape.
    for (spec, expected) in [
        (dir.path().display().to_string(), "cannot be read"),
        // Windows reads file://server/… as the UNC path \\server\…
        ("file://server/maps/x.csv".to_owned(), if cfg!(unix) { "is not this machine" } else { "cannot be read" }),
        ("file:///tmp/%zz.csv".to_owned(), "malformed percent-encoding"),
    ] {
        let f = Fmu::new(md, "odd");
        assert_eq!(f.set_string(f.var("engine_map_file").value_reference, Some(&spec)), fmi2OK);
        assert_eq!(f.init(), fmi2Error, "{spec}");
        assert!(f.errors().join("; ").contains(expected), "{spec}: {:?}", f.errors());
        n += 1;
    }
    write_summary("engine_map", &[("Powertrain", vec![("engine_map_cases", n + 2)])]);
}

/// The resources folder is the instance's, not part of an FMU state: a state taken before
/// initialization by an instance unpacked elsewhere (serialized, as from another process or
/// machine, or in memory) and set into this one initializes with this instance's engine map.
#[test]
fn a_state_set_into_an_instance_keeps_its_resources_folder() {
    let md = &dct_fmu::generated::powertrain::DESCRIPTION;
    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("broken-resources");
    std::fs::create_dir_all(&broken).unwrap();
    std::fs::write(broken.join("engine_map.csv"), "").unwrap();
    let shipped = Fmu::new(md, "shipped");
    let elsewhere = Fmu::with_uri(md, "broken", Some(&file_uri(&broken)), false);
    for (from, into, initializes) in [(&elsewhere, &shipped, true), (&shipped, &elsewhere, false)] {
        let (status, mut state) = from.get_state();
        assert_eq!(status, fmi2OK);
        let (status, mut copy) = into.deserialize(&from.serialize(state).unwrap());
        assert_eq!(status, fmi2OK);
        for (what, s) in [("in memory", state), ("deserialized", copy)] {
            assert_eq!(into.set_state(s), fmi2OK);
            let errors = if into.init() <= fmi2Warning { None } else { Some(into.errors().join("; ")) };
            match errors {
                None => assert!(initializes, "{what}: a state made this instance read another engine map"),
                Some(e) => assert!(!initializes && e.contains("engine_map.csv"), "{what}: {e}"),
            }
            assert_eq!(into.reset(), fmi2OK);
            into.clear();
        }
        assert_eq!(from.free_state(&mut state), fmi2OK);
        assert_eq!(into.free_state(&mut copy), fmi2OK);
    }
}
