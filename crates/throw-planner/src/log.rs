//! The throw log: what a real run records, one JSON object per line (JSON Lines). The format is
//! written down in `docs/throw-log.md`.

use std::io::{BufRead, Write};
use std::path::Path;

use ballistic_fwd::ThrowConfiguration;
use serde::{Deserialize, Serialize};

use crate::error::DataError;
use crate::files;

/// The log format version this crate writes; it reads this one and version 1 (which has no
/// observations).
pub const LOG_VERSION: u32 = 2;

/// An observation of the release, as a high-speed camera or motion capture records it
/// (optional, version 2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReleaseObservation {
    /// When the ball left the hand, from the start of the throw \[s\] (as
    /// `ReleaseState::leave_time`; not when the hand was told to open). `"time"` in the log.
    #[serde(rename = "time")]
    pub leave_time: f64,
    /// Ball centre \[m\] (world frame).
    pub position: [f64; 3],
    /// Ball velocity \[m/s\].
    pub velocity: [f64; 3],
}

/// The joints as the encoders read them during a throw, sampled from its start (optional,
/// version 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EncoderTrace {
    /// Sampling rate \[Hz\].
    pub rate_hz: f64,
    /// Joint names, in chain order.
    pub joint_names: Vec<String>,
    /// Sample times \[s\], increasing.
    pub time: Vec<f64>,
    /// Positions [rad or m], `time.len() × joint_names.len()`, joint-major within a sample.
    pub positions: Vec<f64>,
}

impl EncoderTrace {
    /// The positions of every joint at sample `k`.
    pub fn positions_at(&self, k: usize) -> &[f64] {
        let n = self.joint_names.len();
        &self.positions[k * n..(k + 1) * n]
    }

    fn validate(&self) -> Result<(), String> {
        let n = self.joint_names.len();
        if n == 0 || self.time.is_empty() {
            return Err("encoder trace without joints or samples".into());
        }
        if self.positions.len() != self.time.len() * n {
            return Err(format!(
                "encoder trace: {} positions for {} samples of {} joints",
                self.positions.len(),
                self.time.len(),
                n
            ));
        }
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(format!("encoder trace: rate {} Hz", self.rate_hz));
        }
        if self
            .time
            .iter()
            .chain(&self.positions)
            .any(|v| !v.is_finite())
        {
            return Err("encoder trace: a value is not finite".into());
        }
        if self.time.windows(2).any(|w| w[1] <= w[0]) {
            return Err("encoder trace: times do not increase".into());
        }
        Ok(())
    }
}

/// One real throw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LogEntry {
    /// Format version: [`LOG_VERSION`] for new entries; entries read from a version-1 log keep
    /// 1.
    pub version: u32,
    /// Where the bin was (world frame, floor) \[m\].
    pub target: [f64; 2],
    /// The configuration that was thrown.
    pub configuration: ThrowConfiguration,
    /// Where the forward model `g` said the ball would cross the bin's height \[m\].
    pub predicted_landing: [f64; 2],
    /// Where the ball was measured to cross it \[m\].
    pub measured_landing: [f64; 2],
    /// Free text (e.g. "hit", "bounced off the rim").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
    /// An observation of the release (version 2; optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub release: Option<ReleaseObservation>,
    /// The encoders' trace of the throw (version 2; optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoders: Option<EncoderTrace>,
}

impl LogEntry {
    /// An entry of the current version, without notes.
    pub fn new(
        target: [f64; 2],
        configuration: ThrowConfiguration,
        predicted_landing: [f64; 2],
        measured_landing: [f64; 2],
    ) -> LogEntry {
        LogEntry {
            version: LOG_VERSION,
            target,
            configuration,
            predicted_landing,
            measured_landing,
            notes: None,
            release: None,
            encoders: None,
        }
    }

    /// The same entry with an observation of the release.
    pub fn with_release(mut self, release: ReleaseObservation) -> LogEntry {
        self.release = Some(release);
        self
    }

    /// The same entry with the encoders' trace.
    pub fn with_encoders(mut self, trace: EncoderTrace) -> LogEntry {
        self.encoders = Some(trace);
        self
    }

    /// The same entry with notes.
    pub fn with_notes(mut self, notes: impl Into<String>) -> LogEntry {
        self.notes = Some(notes.into());
        self
    }

    /// Checks the version, that every coordinate is finite, that a version-1 entry has no
    /// observations and that an encoder trace is consistent.
    pub fn validate(&self) -> Result<(), DataError> {
        if self.version != LOG_VERSION && self.version != 1 {
            return Err(DataError::UnsupportedEntryVersion {
                version: self.version,
                supported: LOG_VERSION,
            });
        }
        if self.version == 1 && (self.release.is_some() || self.encoders.is_some()) {
            return Err(DataError::InvalidConfig {
                what: "version",
                reason: "observations (release, encoders) need a version-2 entry",
            });
        }
        if let Some(r) = &self.release {
            if !std::iter::once(r.leave_time)
                .chain(r.position)
                .chain(r.velocity)
                .all(f64::is_finite)
            {
                return Err(DataError::NonFinite {
                    what: "release".to_string(),
                });
            }
        }
        if let Some(t) = &self.encoders {
            t.validate()
                .map_err(|reason| DataError::InvalidTrace { reason })?;
        }
        for (what, v) in [
            ("target", self.target),
            ("predicted_landing", self.predicted_landing),
            ("measured_landing", self.measured_landing),
        ] {
            if !v.iter().all(|c| c.is_finite()) {
                return Err(DataError::NonFinite {
                    what: what.to_string(),
                });
            }
        }
        Ok(())
    }
}

/// A throw log: entries in the order thrown.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ThrowLog {
    entries: Vec<LogEntry>,
}

impl ThrowLog {
    /// An empty log.
    pub fn new() -> ThrowLog {
        ThrowLog::default()
    }

    /// The entries.
    pub fn entries(&self) -> &[LogEntry] {
        &self.entries
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True when there are no entries.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Appends an entry (checked with [`LogEntry::validate`]).
    pub fn push(&mut self, entry: LogEntry) -> Result<(), DataError> {
        entry.validate()?;
        self.entries.push(entry);
        Ok(())
    }

    /// Parses JSON Lines: one entry per line; blank lines are skipped. A line that is not a valid
    /// entry fails the whole read with its 1-based number ([`DataError::BrokenLine`] or
    /// [`DataError::UnsupportedVersion`]); nothing half-read is returned.
    pub fn parse(text: &str) -> Result<ThrowLog, DataError> {
        ThrowLog::from_reader(text.as_bytes())
    }

    /// [`Self::parse`] from a reader.
    pub fn from_reader<R: BufRead>(reader: R) -> Result<ThrowLog, DataError> {
        let mut entries = Vec::new();
        for (i, line) in reader.lines().enumerate() {
            let number = i + 1;
            let line = line.map_err(|e| DataError::BrokenLine {
                line: number,
                reason: e.to_string(),
            })?;
            if line.trim().is_empty() {
                continue;
            }
            entries.push(parse_line(&line, number)?);
        }
        Ok(ThrowLog { entries })
    }

    /// Reads a log file. Every line must be a valid entry: a record torn by a crash mid-append
    /// fails the read with its line number, like any other broken line; [`Self::recover`] reads
    /// the complete records before it.
    pub fn read(path: impl AsRef<Path>) -> Result<ThrowLog, DataError> {
        let path = path.as_ref();
        let file = std::fs::File::open(path).map_err(files::at(path))?;
        ThrowLog::from_reader(std::io::BufReader::new(file))
    }

    /// Reads a log file in which records may have been torn by a crash mid-append: a line that
    /// is a record cut short (its JSON ends early, or its bytes end inside a multi-byte
    /// character) is left out and reported, with its number, in the second value; every other
    /// line must be a valid entry (else the error, as [`Self::read`]; a line whose bytes are not
    /// UTF-8 elsewhere is [`DataError::BrokenLine`] too). No complete throw is lost, and the next
    /// [`Self::append_to_file`] starts on a new line.
    pub fn recover(path: impl AsRef<Path>) -> Result<(ThrowLog, Vec<DataError>), DataError> {
        let bytes = files::read_bytes(path.as_ref())?;
        let (mut log, mut torn) = (ThrowLog::new(), Vec::new());
        for (i, raw) in bytes.split(|&b| b == b'\n').enumerate() {
            let number = i + 1;
            let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
            // The bytes up to a torn end: a write cut inside a character leaves its first bytes.
            let (line, cut_inside_a_character) = match std::str::from_utf8(raw) {
                Ok(line) => (line, false),
                Err(e) if e.error_len().is_none() => {
                    let valid = &raw[..e.valid_up_to()];
                    (std::str::from_utf8(valid).unwrap_or_default(), true)
                }
                Err(e) => {
                    return Err(DataError::BrokenLine {
                        line: number,
                        reason: format!(
                            "not UTF-8 text (byte {} of the line)",
                            e.valid_up_to() + 1
                        ),
                    });
                }
            };
            if line.trim().is_empty() && !cut_inside_a_character {
                continue;
            }
            // Parsed as a value (not skipped over: serde's IgnoredAny calls a number cut after
            // its decimal point invalid, where the value parser says it ended early).
            let cut_short =
                || serde_json::from_str::<serde_json::Value>(line).is_err_and(|j| j.is_eof());
            if cut_inside_a_character {
                if !cut_short() {
                    return Err(DataError::BrokenLine {
                        line: number,
                        reason: "ends inside a multi-byte character but is not a record cut short"
                            .to_string(),
                    });
                }
                torn.push(DataError::BrokenLine {
                    line: number,
                    reason: "a record cut short (inside a multi-byte character)".to_string(),
                });
                continue;
            }
            match parse_line(line, number) {
                Ok(entry) => log.entries.push(entry),
                Err(e) => {
                    if !cut_short() {
                        return Err(e);
                    }
                    torn.push(e);
                }
            }
        }
        Ok((log, torn))
    }

    /// Writes every entry as one line of JSON.
    pub fn write_to<W: Write>(&self, mut w: W) -> Result<(), DataError> {
        for e in &self.entries {
            write_entry(&mut w, e)?;
        }
        Ok(())
    }

    /// Writes the log to a file, replacing it atomically (a temporary file in the same folder,
    /// flushed to disk, renamed over it): a crash leaves the old log or the new one.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), DataError> {
        let mut bytes = Vec::new();
        self.write_to(&mut bytes)?;
        files::write_atomically(path.as_ref(), &bytes)
    }

    /// Appends one entry to a log file (created if missing): what a robot run does after each
    /// throw. The record is serialised first and written in one write of the whole line, on a
    /// new line even after a torn one, then flushed to disk: a crash loses at most the throw in
    /// flight, and two processes appending at once do not interleave (local filesystems).
    pub fn append_to_file(path: impl AsRef<Path>, entry: &LogEntry) -> Result<(), DataError> {
        entry.validate()?;
        files::append_line(path.as_ref(), &serde_json::to_string(entry)?)
    }
}

fn write_entry<W: Write>(w: &mut W, e: &LogEntry) -> Result<(), DataError> {
    serde_json::to_writer(&mut *w, e)?;
    writeln!(w)?;
    Ok(())
}

/// The fields of a record, in the order written (the last two from version 2 on).
const FIELDS: [&str; 8] = [
    "version",
    "target",
    "configuration",
    "predicted_landing",
    "measured_landing",
    "notes",
    "release",
    "encoders",
];

/// A JSON document in which no object has a key twice (deserialising one checks it).
struct UniqueKeys;

impl<'de> Deserialize<'de> for UniqueKeys {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<UniqueKeys, D::Error> {
        d.deserialize_any(UniqueKeys)
    }
}

impl<'de> serde::de::Visitor<'de> for UniqueKeys {
    type Value = UniqueKeys;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, _: bool) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_i64<E>(self, _: i64) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_u64<E>(self, _: u64) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_f64<E>(self, _: f64) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_str<E>(self, _: &str) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_unit<E>(self) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut s: A) -> Result<UniqueKeys, A::Error> {
        while s.next_element::<UniqueKeys>()?.is_some() {}
        Ok(UniqueKeys)
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut m: A) -> Result<UniqueKeys, A::Error> {
        let mut seen = std::collections::BTreeSet::new();
        while let Some(key) = m.next_key::<String>()? {
            m.next_value::<UniqueKeys>()?;
            if seen.contains(&key) {
                return Err(serde::de::Error::custom(format!(
                    "key {key:?} is given twice"
                )));
            }
            seen.insert(key);
        }
        Ok(UniqueKeys)
    }
}

fn parse_line(line: &str, number: usize) -> Result<LogEntry, DataError> {
    let broken = |reason: String| DataError::BrokenLine {
        line: number,
        reason,
    };
    // The version first, so that a record of another version is reported as such rather than
    // by whichever of its fields this version does not know.
    let value: serde_json::Value =
        serde_json::from_str(line).map_err(|e| broken(format!("not JSON: {e}")))?;
    // A key given twice would be read as its last value: refused, at any depth.
    serde_json::from_str::<UniqueKeys>(line).map_err(|e| broken(e.to_string()))?;
    let version = value
        .get("version")
        .ok_or_else(|| broken("no \"version\" field".to_string()))?
        .as_u64()
        .ok_or_else(|| broken("\"version\" is not a non-negative integer".to_string()))?;
    if version != u64::from(LOG_VERSION) && version != 1 {
        return Err(DataError::UnsupportedVersion {
            line: number,
            version,
            supported: LOG_VERSION,
        });
    }
    let version = version as u32;
    // Field by field, so that an error names the field it is in.
    let obj = value
        .as_object()
        .ok_or_else(|| broken("not a JSON object".to_string()))?;
    let known = if version == 1 {
        &FIELDS[..6]
    } else {
        &FIELDS[..]
    };
    if let Some(k) = obj.keys().find(|k| !known.contains(&k.as_str())) {
        return Err(broken(format!(
            "unknown field {k:?} (the fields of version {version} are {})",
            known.join(", ")
        )));
    }
    fn field<T: serde::de::DeserializeOwned>(
        obj: &serde_json::Map<String, serde_json::Value>,
        name: &str,
    ) -> Result<T, String> {
        let v = obj
            .get(name)
            .ok_or_else(|| format!("missing field {name:?}"))?;
        serde_json::from_value(v.clone()).map_err(|e| format!("field {name:?}: {e}"))
    }
    fn optional<T: serde::de::DeserializeOwned>(
        obj: &serde_json::Map<String, serde_json::Value>,
        name: &str,
    ) -> Result<Option<T>, String> {
        match obj.get(name) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(_) => field(obj, name).map(Some),
        }
    }
    let entry = LogEntry {
        version,
        target: field(obj, "target").map_err(broken)?,
        configuration: field(obj, "configuration").map_err(broken)?,
        predicted_landing: field(obj, "predicted_landing").map_err(broken)?,
        measured_landing: field(obj, "measured_landing").map_err(broken)?,
        notes: optional(obj, "notes").map_err(broken)?,
        release: optional(obj, "release").map_err(broken)?,
        encoders: optional(obj, "encoders").map_err(broken)?,
    };
    entry.validate().map_err(|e| broken(e.to_string()))?;
    Ok(entry)
}
