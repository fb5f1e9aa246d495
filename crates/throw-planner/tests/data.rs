//! Throw logs, template libraries, corrections and settings, without a robot.

#![allow(clippy::unwrap_used, clippy::expect_used)] // test code: a failed unwrap is a failed test

use ballistic_fwd::ThrowConfiguration;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use throw_planner::{
    Correction, CorrectionConfig, DataError, EarlyStopping, EncoderTrace, LOG_VERSION, LogEntry,
    ReleaseObservation, TemplateLibrary, ThrowLog,
};

fn config(end: f64) -> ThrowConfiguration {
    ThrowConfiguration::from_json(&format!(
        r#"{{"joints": [{{"name": "swing", "active": {{"start": 0.5, "end": {end}, "t1": 0.2,
        "t2": 0.4, "p2": 0.2, "t3": 0.6, "p3": -1.2, "t4": 0.8, "duration": 0.8}}}}]}}"#
    ))
    .unwrap()
}

fn entry(g: [f64; 2], m: [f64; 2]) -> LogEntry {
    LogEntry::new(g, config(-1.5), g, m)
}

fn log_text(entries: &[LogEntry]) -> String {
    let log = {
        let mut l = ThrowLog::new();
        for e in entries {
            l.push(e.clone()).unwrap();
        }
        l
    };
    let mut buf = Vec::new();
    log.write_to(&mut buf).unwrap();
    String::from_utf8(buf).unwrap()
}

#[test]
fn a_log_round_trips_through_json_lines() {
    let entries = vec![
        entry([1.5, 0.1], [1.45, 0.12]).with_notes("hit"),
        entry([2.0, -0.3], [1.9, -0.28]),
    ];
    let text = log_text(&entries);
    assert_eq!(text.lines().count(), 2);
    assert!(text.lines().all(|l| l.starts_with("{\"version\":2,")));
    let log = ThrowLog::parse(&text).unwrap();
    assert_eq!(log.entries(), &entries[..]);
    // Blank lines are skipped; the notes field is optional.
    let log = ThrowLog::parse(&format!("\n{text}\n\n")).unwrap();
    assert_eq!(log.len(), 2);
    assert_eq!(log.entries()[1].notes, None);
    assert_eq!(log.entries()[0].notes.as_deref(), Some("hit"));
}

#[test]
fn version_1_logs_are_still_read_and_version_2_carries_observations() {
    // A line written by the version-1 format (no observations).
    let v2 = log_text(&[entry([1.5, 0.1], [1.45, 0.12])]);
    let v1 = v2.replacen("\"version\":2", "\"version\":1", 1);
    let log = ThrowLog::parse(&v1).unwrap();
    assert_eq!(log.entries()[0].version, 1);
    assert_eq!(log.entries()[0].measured_landing, [1.45, 0.12]);
    // Written back, it stays version 1.
    assert_eq!(log_text(log.entries()), v1);
    // Version 2 with a release observation and an encoder trace round-trips.
    let release = ReleaseObservation {
        leave_time: 0.41,
        position: [0.4, -0.2, 1.1],
        velocity: [3.0, 0.5, 1.9],
    };
    let trace = EncoderTrace {
        rate_hz: 500.0,
        joint_names: vec!["swing".into()],
        time: vec![0.0, 0.002, 0.004],
        positions: vec![0.5, 0.5, 0.49],
    };
    let e = entry([1.5, 0.1], [1.45, 0.12])
        .with_release(release)
        .with_encoders(trace.clone());
    let text = log_text(std::slice::from_ref(&e));
    let back = ThrowLog::parse(&text).unwrap();
    assert_eq!(back.entries()[0], e);
    assert_eq!(
        back.entries()[0].encoders.as_ref().unwrap().positions_at(2),
        &[0.49]
    );
    // Observations in a version-1 line are unknown fields of that version.
    let bad = text.replacen("\"version\":2", "\"version\":1", 1);
    match ThrowLog::parse(&bad) {
        Err(DataError::BrokenLine { line: 1, reason }) => {
            assert!(reason.contains("version 1"), "{reason}")
        }
        other => panic!("expected BrokenLine, got {other:?}"),
    }
    // An inconsistent trace is refused, naming what is wrong.
    let short = EncoderTrace {
        positions: vec![0.5],
        ..trace
    };
    let mut log = ThrowLog::new();
    assert!(matches!(
        log.push(entry([1.5, 0.1], [1.45, 0.12]).with_encoders(short)),
        Err(DataError::InvalidTrace { .. })
    ));
    let mut nan = e.clone();
    nan.release = Some(ReleaseObservation {
        leave_time: f64::NAN,
        ..release
    });
    assert!(matches!(log.push(nan), Err(DataError::NonFinite { .. })));
}

#[test]
fn a_broken_line_is_reported_by_number_and_nothing_is_kept() {
    let good = log_text(&[entry([1.5, 0.1], [1.45, 0.12])]);
    let good = good.trim_end();
    let cases = [
        ("{not json", "not JSON"),
        (r#"{"target": [1, 2]}"#, "no \"version\""),
        (r#"{"version": "one"}"#, "\"version\" is not"),
        (
            &good.replace("\"target\":[1.5,0.1]", "\"target\":[1.5]"),
            "target",
        ),
        (
            &good.replace(
                "\"measured_landing\"",
                "\"nots\":\"x\",\"measured_landing\"",
            ),
            "nots",
        ),
        (
            &good.replace(",\"measured_landing\":[1.45,0.12]", ""),
            "measured_landing",
        ),
        (&good.replace("\"target\"", "\"tagret\""), "tagret"),
        (
            &good.replace("\"duration\":0.8", "\"duration\":-0.8"),
            "field \"configuration\": joint \"swing\"",
        ),
    ];
    for (bad, what) in cases {
        let text = format!("{good}\n\n{bad}\n{good}\n");
        match ThrowLog::parse(&text) {
            Err(DataError::BrokenLine { line, reason }) => {
                assert_eq!(line, 3, "{bad}");
                assert!(reason.contains(what), "{reason:?} should mention {what:?}");
            }
            other => panic!("{bad}: expected BrokenLine, got {other:?}"),
        }
    }
    let newer = good.replacen("\"version\":2", "\"version\":3", 1);
    match ThrowLog::parse(&format!("{good}\n{newer}\n")) {
        Err(DataError::UnsupportedVersion {
            line: 2,
            version: 3,
            supported,
        }) => assert_eq!(supported, LOG_VERSION),
        other => panic!("expected UnsupportedVersion, got {other:?}"),
    }
    // A version too large for any integer type but u64 is reported as written.
    let far = good.replacen("\"version\":2", "\"version\":100000000000", 1);
    let e = ThrowLog::parse(&far).unwrap_err();
    assert!(e.to_string().contains("100000000000"), "{e}");
    let e = ThrowLog::parse(&format!("{good}\n{{]")).unwrap_err();
    assert!(e.to_string().starts_with("throw log line 2:"), "{e}");
}

#[test]
fn a_key_given_twice_is_a_broken_line() {
    let line = log_text(&[entry([1.5, 0.1], [1.45, 0.12])]);
    let line = line.trim_end();
    // At the top, and inside the configuration.
    let top = line.replacen("{", r#"{"target": [9.0, 9.0], "#, 1);
    let inner = line.replacen(r#""name":"swing""#, r#""name":"swing","name":"swing""#, 1);
    assert_ne!(
        inner, line,
        "the record has no joint name to repeat: {line}"
    );
    for bad in [top, inner] {
        let e = ThrowLog::parse(&format!("{line}\n{bad}\n")).unwrap_err();
        assert!(
            matches!(&e, DataError::BrokenLine { line: 2, reason } if reason.contains("given twice")),
            "{e:?}"
        );
    }
}

#[test]
fn entries_with_non_finite_values_are_refused() {
    let mut log = ThrowLog::new();
    let e = entry([1.5, f64::NAN], [1.4, 0.0]);
    assert!(matches!(log.push(e), Err(DataError::NonFinite { .. })));
    let mut e = entry([1.5, 0.0], [1.4, 0.0]);
    e.version = 9;
    assert!(matches!(
        log.push(e.clone()),
        Err(DataError::UnsupportedEntryVersion { version: 9, .. })
    ));
    let path = std::env::temp_dir().join(format!("throw-planner-v9-{}.jsonl", std::process::id()));
    assert!(ThrowLog::append_to_file(&path, &e).is_err());
    assert!(!path.exists(), "nothing written for a refused entry");
    assert!(log.is_empty());
}

#[test]
fn log_files_are_appended_to_and_read_back() {
    let dir = std::env::temp_dir().join(format!("throw-planner-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("log.jsonl");
    let _ = std::fs::remove_file(&path);
    let a = entry([1.5, 0.1], [1.45, 0.12]);
    let b = entry([2.0, -0.3], [1.9, -0.28]);
    ThrowLog::append_to_file(&path, &a).unwrap();
    ThrowLog::append_to_file(&path, &b).unwrap();
    let log = ThrowLog::read(&path).unwrap();
    assert_eq!(log.entries(), &[a, b]);
    log.save(dir.join("copy.jsonl")).unwrap();
    assert_eq!(ThrowLog::read(dir.join("copy.jsonl")).unwrap(), log);
    // A missing file is named in the error.
    let missing = dir.join("missing.jsonl");
    let e = ThrowLog::read(&missing).unwrap_err();
    assert!(
        matches!(&e, DataError::File { path, .. } if *path == missing),
        "{e:?}"
    );
    assert!(e.to_string().contains("missing.jsonl"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn scratch_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("throw-planner-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_torn_last_record_loses_only_itself() {
    let dir = scratch_dir("torn");
    let path = dir.join("log.jsonl");
    let (a, b, c) = (
        entry([1.5, 0.1], [1.45, 0.12]),
        entry([2.0, -0.3], [1.9, -0.28]),
        entry([1.7, 0.2], [1.69, 0.21]),
    );
    // Two complete records and half of a third, as a crash mid-append leaves them.
    let text = log_text(&[a.clone(), b.clone()]);
    let third = serde_json::to_string(&c).unwrap();
    std::fs::write(&path, format!("{text}{}", &third[..third.len() / 2])).unwrap();
    // The strict read says where; the recovering one keeps both complete throws.
    let e = ThrowLog::read(&path).unwrap_err();
    assert!(matches!(e, DataError::BrokenLine { line: 3, .. }), "{e:?}");
    let (log, torn) = ThrowLog::recover(&path).unwrap();
    assert_eq!(log.entries(), &[a.clone(), b.clone()]);
    assert!(
        matches!(torn[..], [DataError::BrokenLine { line: 3, .. }]),
        "{torn:?}"
    );
    // The next append lands on its own line; the recovering read keeps every complete throw.
    ThrowLog::append_to_file(&path, &c).unwrap();
    let e = ThrowLog::read(&path).unwrap_err();
    assert!(matches!(e, DataError::BrokenLine { line: 3, .. }), "{e:?}");
    let (log, torn) = ThrowLog::recover(&path).unwrap();
    assert_eq!(log.entries(), &[a.clone(), b.clone(), c.clone()]);
    assert_eq!(torn.len(), 1);
    let lines: Vec<String> = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    assert_eq!(lines.len(), 4);
    assert_eq!(lines[3], third);
    // A complete last line without its newline is a record, not a torn one.
    std::fs::write(&path, format!("{text}{third}")).unwrap();
    let (log, torn) = ThrowLog::recover(&path).unwrap();
    assert_eq!(log.entries(), &[a, b, c]);
    assert!(torn.is_empty());
    // A line that is not a record cut short is an error for the recovering read too.
    std::fs::write(&path, format!("not a record\n{text}")).unwrap();
    assert!(matches!(
        ThrowLog::recover(&path),
        Err(DataError::BrokenLine { line: 1, .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_record_torn_at_any_byte_keeps_every_complete_one() {
    let dir = scratch_dir("torn-utf8");
    let path = dir.join("log.jsonl");
    let (a, b) = (
        entry([1.5, 0.1], [1.45, 0.12]),
        entry([2.0, -0.3], [1.9, -0.28]),
    );
    // Notes of one-, two-, three- and four-byte characters.
    let c = entry([1.7, 0.2], [1.69, 0.21]).with_notes("é ß € 😀 — ü");
    let d = entry([1.2, 0.0], [1.21, 0.01]);
    let text = log_text(&[a.clone(), b.clone()]);
    let third = serde_json::to_string(&c).unwrap().into_bytes();
    assert!(std::str::from_utf8(&third).unwrap().contains('😀'));
    let mut inside_a_character = 0;
    for cut in 1..third.len() {
        let mut bytes = text.clone().into_bytes();
        bytes.extend_from_slice(&third[..cut]);
        std::fs::write(&path, &bytes).unwrap();
        inside_a_character += usize::from(std::str::from_utf8(&third[..cut]).is_err());
        let (log, torn) = ThrowLog::recover(&path).unwrap();
        assert_eq!(log.entries(), &[a.clone(), b.clone()], "cut at byte {cut}");
        assert!(
            matches!(torn[..], [DataError::BrokenLine { line: 3, .. }]),
            "cut at byte {cut}: {torn:?}"
        );
        // The strict read says which line; a later append stays readable.
        let e = ThrowLog::read(&path).unwrap_err();
        assert!(matches!(e, DataError::BrokenLine { line: 3, .. }), "{e:?}");
        ThrowLog::append_to_file(&path, &d).unwrap();
        let (log, torn) = ThrowLog::recover(&path).unwrap();
        assert_eq!(
            log.entries(),
            &[a.clone(), b.clone(), d.clone()],
            "cut at byte {cut}"
        );
        assert_eq!(torn.len(), 1);
    }
    // é, ß, €, 😀, — and ü: 1 + 1 + 2 + 3 + 2 + 1 offsets inside a character.
    assert_eq!(inside_a_character, 10);
    // Bytes that are not UTF-8 in the middle of a line are a broken line, not a torn one.
    let mut bytes = text.into_bytes();
    bytes.extend_from_slice(b"{\"version\": 2, \"notes\": \"\xff\"}\n");
    std::fs::write(&path, &bytes).unwrap();
    let e = ThrowLog::recover(&path).unwrap_err();
    assert!(matches!(e, DataError::BrokenLine { line: 3, .. }), "{e:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// With `THROW_LOG_WRITER=<path>,<count>,<tag>` this test is a child process that appends
/// `count` entries to `path` (the two-process test below starts two).
#[test]
fn concurrent_appender_child() {
    let Ok(spec) = std::env::var("THROW_LOG_WRITER") else {
        return;
    };
    let parts: Vec<&str> = spec.split(',').collect();
    let (path, count, tag): (&str, usize, f64) = (
        parts[0],
        parts[1].parse().unwrap(),
        parts[2].parse().unwrap(),
    );
    // Tag 3 (the killed writer) writes notes of two-byte characters, so that a kill can cut a
    // record inside one.
    let notes = if tag == 3.0 {
        "é".repeat(1000)
    } else {
        "x".repeat(800)
    };
    for i in 0..count {
        let e = entry([tag, i as f64 * 1e-3], [tag, 0.0]).with_notes(notes.clone());
        ThrowLog::append_to_file(path, &e).unwrap();
    }
}

#[test]
fn two_processes_appending_at_once_lose_nothing() {
    let dir = scratch_dir("concurrent");
    let path = dir.join("log.jsonl");
    std::fs::remove_file(&path).ok();
    let exe = std::env::current_exe().unwrap();
    let count = 300;
    let children: Vec<_> = [1.0, 2.0]
        .iter()
        .map(|tag| {
            std::process::Command::new(&exe)
                .args([
                    "--exact",
                    "concurrent_appender_child",
                    "--test-threads",
                    "1",
                ])
                .env(
                    "THROW_LOG_WRITER",
                    format!("{},{count},{tag}", path.display()),
                )
                .stdout(std::process::Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    let log = ThrowLog::read(&path).unwrap();
    assert_eq!(log.len(), 2 * count);
    for tag in [1.0, 2.0] {
        let mine = log
            .entries()
            .iter()
            .filter(|e| e.measured_landing[0] == tag);
        assert_eq!(mine.count(), count);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_writer_killed_mid_run_loses_no_complete_throw() {
    let dir = scratch_dir("killed");
    let path = dir.join("log.jsonl");
    std::fs::remove_file(&path).ok();
    let exe = std::env::current_exe().unwrap();
    let mut child = std::process::Command::new(&exe)
        .args([
            "--exact",
            "concurrent_appender_child",
            "--test-threads",
            "1",
        ])
        .env("THROW_LOG_WRITER", format!("{},1000000,3", path.display()))
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill it once it has written some throws (its records are ~2.1 kB: 2 000 bytes of "é"
    // notes; 60 kB is more than 25 of them, so at least 10 are complete whenever it is killed).
    let start = std::time::Instant::now();
    while std::fs::metadata(&path).map_or(0, |m| m.len()) < 60_000 {
        assert!(start.elapsed().as_secs() < 60, "the writer wrote nothing");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let (log, _torn) = ThrowLog::recover(&path).unwrap();
    let complete = std::fs::read(&path)
        .unwrap()
        .iter()
        .filter(|&&b| b == b'\n')
        .count();
    assert!(
        log.len() >= complete && log.len() >= 10,
        "{} of {complete}",
        log.len()
    );
    // The next throw is appended on its own line and read back with all the others.
    let next = entry([4.0, 0.0], [4.0, 0.0]);
    ThrowLog::append_to_file(&path, &next).unwrap();
    let (after, _) = ThrowLog::recover(&path).unwrap();
    assert_eq!(after.entries().last(), Some(&next));
    assert!(after.len() > log.len());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_nearest_template_is_found_by_landing() {
    let mut lib = TemplateLibrary::new();
    assert!(lib.nearest([1.0, 0.0]).is_none());
    lib.add(config(-1.5), [1.0, 0.0]).unwrap();
    lib.add(config(-1.4), [2.0, 0.5]).unwrap();
    lib.add(config(-1.3), [2.0, 0.5]).unwrap(); // equal landing: the first one wins
    lib.add(config(-1.2), [1.6, -0.8]).unwrap();
    assert_eq!(lib.nearest([1.9, 0.4]).unwrap().0, 1);
    assert_eq!(lib.nearest([1.2, -0.2]).unwrap().0, 0);
    assert_eq!(lib.nearest([1.7, -1.0]).unwrap().0, 3);
    assert!(lib.add(config(-1.0), [f64::NAN, 0.0]).is_err());
    let back = TemplateLibrary::from_json(&lib.to_json().unwrap()).unwrap();
    assert_eq!(back, lib);
    assert!(TemplateLibrary::from_json(r#"{"version": 7, "templates": []}"#).is_err());
    assert!(matches!(
        TemplateLibrary::from_json("[1, 2"),
        Err(DataError::Json(_))
    ));
}

/// Throws over the operating range whose measured landing is `map(predicted)`.
fn entries(map: impl Fn([f64; 2]) -> [f64; 2]) -> Vec<LogEntry> {
    let mut v = Vec::new();
    for i in 0..5 {
        for j in 0..4 {
            let g = [1.0 + 1.5 * i as f64 / 4.0, -1.0 + 2.0 * j as f64 / 3.0];
            v.push(entry(g, map(g)));
        }
    }
    v
}

#[test]
fn the_default_correction_learns_an_affine_gap_to_a_millimetre_and_the_papers_form_does_not() {
    let data = entries(|g| [0.93 * g[0] + 0.06, 1.05 * g[1] - 0.04]);
    let train = |c: &CorrectionConfig| {
        Correction::train(&data, c, &mut ChaCha8Rng::seed_from_u64(1)).unwrap()
    };
    let ours = train(&CorrectionConfig::default());
    let r = ours.report().unwrap();
    assert!(r.uncorrected_rms > 0.08, "{r:?}");
    assert!(r.train_rms < 2e-3, "{r:?}");
    assert!(r.leave_one_out_rms.unwrap() < 1e-2, "{r:?}");
    assert!(ours.is_residual());
    // Its RMS is what applying it gives.
    let rms = (data
        .iter()
        .map(|e| {
            let c = ours.apply(e.predicted_landing).unwrap();
            (c[0] - e.measured_landing[0]).powi(2) + (c[1] - e.measured_landing[1]).powi(2)
        })
        .sum::<f64>()
        / data.len() as f64)
        .sqrt();
    assert!(
        (rms - r.train_rms).abs() < 1e-12,
        "{rms} vs {}",
        r.train_rms
    );
    // The paper's form (n(g) directly, tanh outputs) plateaus far above it (see CorrectionConfig).
    let paper = train(&CorrectionConfig::paper());
    assert!(!paper.is_residual());
    assert!(paper.report().unwrap().train_rms > 10.0 * r.train_rms);
    // Saved and loaded, it corrects the same.
    let back = Correction::from_json(&ours.to_json().unwrap()).unwrap();
    assert_eq!(
        back.apply([1.7, 0.2]).unwrap(),
        ours.apply([1.7, 0.2]).unwrap()
    );
}

#[test]
fn identical_seeds_train_identical_corrections() {
    let data = entries(|g| [g[0] + 0.1 * g[1], g[1] - 0.05]);
    let c = CorrectionConfig {
        leave_one_out: false,
        ..CorrectionConfig::default()
    };
    let a = Correction::train(&data, &c, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
    let b = Correction::train(&data, &c, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
    let other = Correction::train(&data, &c, &mut ChaCha8Rng::seed_from_u64(4)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, other);
    assert_eq!(a.report().unwrap().leave_one_out_rms, None);
}

#[test]
fn a_malformed_stored_correction_is_an_error_when_read_not_a_panic_when_used() {
    let data = entries(|g| [g[0] + 0.1 * g[1], g[1] - 0.05]);
    let c = CorrectionConfig {
        leave_one_out: false,
        ..CorrectionConfig::default()
    };
    let good = Correction::train(&data, &c, &mut ChaCha8Rng::seed_from_u64(3)).unwrap();
    let v: serde_json::Value = serde_json::from_str(&good.to_json().unwrap()).unwrap();
    let with = |field: &str, value: serde_json::Value| {
        let mut v = v.clone();
        v["network"][field] = value;
        Correction::from_json(&v.to_string())
    };
    for (field, value) in [
        ("layers", serde_json::json!([])),
        ("layers", serde_json::json!([2, u64::MAX, 2])),
        ("weights", serde_json::json!([0.1, 0.2])),
        ("steepness", serde_json::json!(0.0)),
    ] {
        let e = with(field, value.clone());
        assert!(e.is_err(), "{field} = {value}: read as a correction");
    }
    // A file of another format version says which, and which is read.
    let mut newer = v.clone();
    newer["version"] = serde_json::json!(99);
    let e = Correction::from_json(&newer.to_string()).unwrap_err();
    assert!(
        matches!(e, DataError::UnsupportedFileVersion { version: 99, .. }),
        "{e:?}"
    );
    assert!(
        e.to_string().starts_with("correction of format version 99"),
        "{e}"
    );
    let lib = TemplateLibrary::from_log(&ThrowLog::new());
    let mut lib: serde_json::Value = serde_json::from_str(&lib.to_json().unwrap()).unwrap();
    lib["version"] = serde_json::json!(7);
    let e = TemplateLibrary::from_json(&lib.to_string()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("template library of format version 7"),
        "{e}"
    );
}

#[test]
fn early_stopping_holds_out_throws() {
    let data = entries(|g| [0.95 * g[0], g[1] + 0.02]);
    let c = CorrectionConfig {
        epochs: 3000,
        early_stopping: Some(EarlyStopping {
            holdout_every: 4,
            patience: 30,
        }),
        ..CorrectionConfig::default()
    };
    let corr = Correction::train(&data, &c, &mut ChaCha8Rng::seed_from_u64(2)).unwrap();
    let r = corr.report().unwrap();
    assert!(r.epochs < 3000, "{r:?}");
    assert!(r.train_rms < r.uncorrected_rms, "{r:?}");
}

#[test]
fn training_on_too_little_data_or_bad_settings_is_a_typed_error() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let data = entries(|g| g);
    assert!(matches!(
        Correction::train(&[], &CorrectionConfig::default(), &mut rng),
        Err(DataError::NotEnoughData { got: 0, need: 2 })
    ));
    assert!(matches!(
        Correction::train(&data[..1], &CorrectionConfig::default(), &mut rng),
        Err(DataError::NotEnoughData { got: 1, need: 2 })
    ));
    for bad in [
        CorrectionConfig {
            hidden: 0,
            ..CorrectionConfig::default()
        },
        CorrectionConfig {
            epochs: 0,
            ..CorrectionConfig::default()
        },
        CorrectionConfig {
            init_range: f64::NAN,
            ..CorrectionConfig::default()
        },
        CorrectionConfig {
            early_stopping: Some(EarlyStopping {
                holdout_every: 1,
                patience: 10,
            }),
            ..CorrectionConfig::default()
        },
    ] {
        assert!(
            matches!(
                Correction::train(&data, &bad, &mut rng),
                Err(DataError::InvalidConfig { .. })
            ),
            "{bad:?}"
        );
    }
    let wrong = rprop_mlp::Mlp::new(&[3, 4, 2], rprop_mlp::OutputActivation::Linear).unwrap();
    assert!(matches!(
        Correction::from_network(wrong, true),
        Err(DataError::InvalidConfig {
            what: "network",
            ..
        })
    ));
}
